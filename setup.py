"""ROS 2 (ament_python) package ``dexter``: the Dexter arm driver suite."""

from glob import glob

from setuptools import Extension, find_packages, setup

PACKAGE = "dexter"

setup(
    name=PACKAGE,
    version="0.1.0",
    packages=find_packages(include=["dexter_model*", "dexter_driver*", "dexter_planner*", "dexter_control*", "dexter_cli*",
                                    "dexter_common*", "dexter_testing*"]),
    data_files=[
        ("share/ament_index/resource_index/packages", [f"resource/{PACKAGE}"]),
        (f"share/{PACKAGE}", ["package.xml"]),
        (f"share/{PACKAGE}/config", glob("config/*.yaml")),
    ],
    # The servo step's per-joint loops in C (dexter_driver/hardware/servo_kernel.py); no fused multiply-add,
    # so that they give the same bits as the Python loops.
    ext_modules=[Extension("dexter_driver.hardware._servo_kernel", ["dexter_driver/hardware/_servo_kernel.c"],
                           extra_compile_args=["-O2", "-ffp-contract=off"])],
    install_requires=["setuptools"],
    zip_safe=False,
    maintainer="Dexter maintainers",
    maintainer_email="maintainers@dexter-robotics.org",
    description="ROS 2 driver suite emulating the Dexter 8-DOF arm on a PyBullet simulation",
    license="Apache-2.0",
    entry_points={
        "console_scripts": [
            "dexter = dexter_cli.main:main",
            "dexter_driver = dexter_driver.node:main",
            "dexter_planner = dexter_planner.node:main",
            "dexter_controller = dexter_control.node:main",
        ],
        # The dexter_arm fixture for users' own integration tests: a plain `pytest` loads it (it imports
        # only pytest until a test asks for the fixture).
        "pytest11": ["dexter = dexter_testing.user_plugin"],
    },
)
