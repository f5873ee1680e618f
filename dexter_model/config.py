"""Locating and loading robot configuration files (``config/*.yaml``)."""

import os
from pathlib import Path

import yaml

PACKAGE_NAME = "dexter"


def config_dir():
    """Directory holding the installed configuration files.

    Looks in the ROS package share directory first (colcon install), then in
    ``<prefix>/share/dexter/config`` of the running Python (pip install), and
    finally in the source tree (editable install).

    Returns
    -------
    pathlib.Path
        Directory containing ``dexter.yaml``.
    """
    candidates = []
    try:
        from ament_index_python.packages import get_package_share_directory

        candidates.append(Path(get_package_share_directory(PACKAGE_NAME)) / "config")
    except Exception:  # noqa: BLE001 - not installed as a ROS package: fall through
        pass
    candidates.append(Path(os.sys.prefix) / "share" / PACKAGE_NAME / "config")
    candidates.append(Path(__file__).resolve().parents[1] / "config")
    for candidate in candidates:
        if (candidate / "dexter.yaml").is_file():
            return candidate
    raise FileNotFoundError(
        "no dexter.yaml found in " + ", ".join(str(c) for c in candidates)
    )


def config_path(name_or_path="dexter"):
    """Path of a configuration given a bare name (``"scara"``) or a file path.

    A value with a ``.yaml``/``.yml`` suffix or a directory part is a file path;
    anything else is a name in :func:`config_dir`.

    Raises
    ------
    FileNotFoundError
        The file does not exist; the message names the path looked at (and, for
        a bare name, the names that exist).
    """
    candidate = Path(name_or_path)
    if candidate.suffix in (".yaml", ".yml") or len(candidate.parts) > 1:
        if not candidate.is_file():
            raise FileNotFoundError(f"configuration file not found: {candidate}")
        return candidate
    directory = config_dir()
    path = directory / f"{name_or_path}.yaml"
    if not path.is_file():
        names = ", ".join(sorted(p.stem for p in directory.glob("*.yaml")))
        raise FileNotFoundError(f"configuration '{name_or_path}' not found: no {path} (installed: {names}; "
                                "or give the path of a .yaml file)")
    return path


def load_config(name_or_path="dexter"):
    """Load a robot configuration as a plain dictionary.

    Parameters
    ----------
    name_or_path : str or pathlib.Path
        A configuration name in the installed config directory, or a path.

    Returns
    -------
    dict
        The parsed YAML document.
    """
    with open(config_path(name_or_path), encoding="utf-8") as stream:
        return yaml.safe_load(stream)
