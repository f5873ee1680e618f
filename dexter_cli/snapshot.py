"""``dexter snapshot -o FILE.png``: a picture of the arm in its current pose, rendered offscreen.

The arm is drawn by a PyBullet world of this command (DIRECT mode, the
TinyRenderer: no display needed) loaded with the running driver's URDF (its
``robot_description`` parameter) on its mount above a floor, with the joints
set from ``read_arm_q``. The camera looks at ``--target`` (m, base frame) from
``--distance`` m, turned by ``--yaw`` about the vertical and tilted by
``--pitch`` (deg).
"""

import math
import os
import sys
import tempfile

from .common import EXIT_FAILED, EXIT_OK, finite_float, image_size, open_session, positive_float
from .read import read_q

DEFAULT_TARGET_M = (0.3, -0.35, -0.15)


def add_parser(sub, ros):
    """Register ``snapshot``."""
    parser = sub.add_parser("snapshot", parents=[ros], help="render the arm's current pose to a PNG (no display)",
                            description=__doc__.split("\n\n", 1)[1])
    parser.add_argument("-o", "--output", required=True, metavar="FILE.png", help="image to write")
    parser.add_argument("--size", type=image_size, default=(800, 600), metavar="WxH",
                        help="image size in pixels (default 800x600)")
    parser.add_argument("--yaw", type=finite_float, default=15.0, metavar="DEG", help="camera yaw, deg (default 15)")
    parser.add_argument("--pitch", type=finite_float, default=-25.0, metavar="DEG",
                        help="camera pitch, deg, negative looks down (default -25)")
    parser.add_argument("--distance", type=positive_float, default=1.7, metavar="M",
                        help="camera distance to the target, m (default 1.7)")
    parser.add_argument("--target", type=finite_float, nargs=3, default=list(DEFAULT_TARGET_M), metavar=("X", "Y", "Z"),
                        help="point looked at, m in the base frame (default 0.3 -0.35 -0.15)")
    parser.add_argument("--fov", type=positive_float, default=50.0, metavar="DEG",
                        help="vertical field of view, deg (default 50)")
    parser.add_argument("--no-caption", action="store_true", help="leave out the joint angles under the picture")
    parser.set_defaults(run=run, subparser=parser)


def driver_description(session):
    """(URDF text, configuration name) from the running driver's parameters."""
    values = session.parameters("dexter_driver", ["robot_description", "config"])
    urdf, config = (v.string_value for v in values)
    if not urdf:
        raise LookupError(f"the driver in {session.ns} has no robot_description parameter")
    return urdf, config or "dexter"


def mount_height_m(config):
    """Height of the arm's base above the floor in the configuration, m (0 when it cannot be read)."""
    from dexter_model import load_config

    try:
        return float(load_config(config).get("mount_height_mm", 0.0)) / 1000.0
    except (OSError, ValueError):
        return 0.0


def render(urdf, q_deg, mount_m, size, camera):
    """RGB image (height, width, 3 uint8) of the arm at ``q_deg`` (joint angles J0.., deg)."""
    import numpy as np
    import pybullet
    import pybullet_data

    client = pybullet.connect(pybullet.DIRECT)
    try:
        pybullet.setAdditionalSearchPath(pybullet_data.getDataPath(), physicsClientId=client)
        pybullet.loadURDF("plane.urdf", physicsClientId=client)
        if mount_m > 0.0:  # the column the arm is mounted on
            column = pybullet.createVisualShape(pybullet.GEOM_CYLINDER, radius=0.09, length=mount_m - 0.12,
                                                rgbaColor=[0.55, 0.55, 0.6, 1.0], physicsClientId=client)
            pybullet.createMultiBody(0.0, baseVisualShapeIndex=column, basePosition=[0.0, 0.0, (mount_m - 0.12) / 2],
                                     physicsClientId=client)
        with tempfile.NamedTemporaryFile("w", suffix=".urdf", delete=False) as handle:
            handle.write(urdf)
        try:
            body = pybullet.loadURDF(handle.name, basePosition=[0.0, 0.0, mount_m], useFixedBase=True,
                                     flags=pybullet.URDF_MAINTAIN_LINK_ORDER, physicsClientId=client)
        finally:
            os.unlink(handle.name)
        movable = [j for j in range(pybullet.getNumJoints(body, physicsClientId=client))
                   if pybullet.getJointInfo(body, j, physicsClientId=client)[2] != pybullet.JOINT_FIXED]
        for joint, value in zip(movable, q_deg):
            pybullet.resetJointState(body, joint, math.radians(value), physicsClientId=client)
        width, height = size
        target = [camera["target"][0], camera["target"][1], camera["target"][2] + mount_m]
        view = pybullet.computeViewMatrixFromYawPitchRoll(target, camera["distance"], camera["yaw"], camera["pitch"],
                                                          0.0, 2, physicsClientId=client)
        projection = pybullet.computeProjectionMatrixFOV(camera["fov"], width / height, 0.05, 20.0,
                                                         physicsClientId=client)
        _, _, rgba, _, _ = pybullet.getCameraImage(width, height, view, projection, shadow=1,
                                                   lightDirection=[1.0, -1.0, 2.0],
                                                   renderer=pybullet.ER_TINY_RENDERER, physicsClientId=client)
        return np.reshape(np.asarray(rgba, dtype=np.uint8), (height, width, 4))[:, :, :3]
    finally:
        pybullet.disconnect(client)


def save_png(rgb, path, caption=None):
    """Write an RGB array as PNG, with an optional caption line at the bottom."""
    from PIL import Image, ImageDraw

    image = Image.fromarray(rgb, "RGB")
    if caption:
        draw = ImageDraw.Draw(image)
        box = draw.textbbox((0, 0), caption)
        y = image.height - (box[3] - box[1]) - 8
        draw.rectangle([0, y - 4, image.width, image.height], fill=(255, 255, 255))
        draw.text((8, y), caption, fill=(20, 20, 20))
    image.save(path, format="PNG")


def run(args, parser, session=None):
    """Render the arm's current pose; returns the exit code."""
    if not args.output.endswith(".png"):
        args.subparser.error(f"the output must be a .png file, got '{args.output}'")
    with open_session(args, session) as s:
        try:
            urdf, config = driver_description(s)
        except LookupError as error:
            print(f"dexter: {error}", file=sys.stderr)
            return EXIT_FAILED
        reading = read_q(s)
    if not reading.success:
        print(f"dexter: the driver could not read the arm: {reading.message}", file=sys.stderr)
        return EXIT_FAILED
    camera = {"yaw": args.yaw, "pitch": args.pitch, "distance": args.distance, "target": args.target,
              "fov": args.fov}
    rgb = render(urdf, list(reading.q), mount_height_m(config), args.size, camera)
    caption = None if args.no_caption else "q = [" + ", ".join(f"{v:.1f}" for v in reading.q) + "] deg"
    save_png(rgb, args.output, caption)
    print(f"wrote {args.output} ({args.size[0]}x{args.size[1]} px, q = {' '.join(f'{v:.3f}' for v in reading.q)} deg)")
    return EXIT_OK
