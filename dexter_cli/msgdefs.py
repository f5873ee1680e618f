"""Full message definitions (``ros2msg``) of ROS types, as rosbag2 embeds them in MCAP schemas.

The text of a type is its ``.msg`` file from the package's share directory,
followed by the definition of every type it uses (recursively, each once),
each after a line of 80 ``=`` and a ``MSG: package/Type`` line. Readers such
as Foxglove, PlotJuggler and ``mcap_ros2`` decode the messages with it.
"""

import os
import re
import sys
from pathlib import Path

PRIMITIVES = {"bool", "byte", "char", "float32", "float64", "int8", "uint8", "int16", "uint16", "int32", "uint32",
              "int64", "uint64", "string", "wstring"}
SEPARATOR = "=" * 80
_TYPE_NAME = re.compile(r"^([A-Za-z0-9_]+)/(?:msg/)?([A-Za-z0-9_]+)$")


class DefinitionNotFound(LookupError):
    """No ``.msg`` file for a type in its package's share directory."""


def split_type(type_name):
    """``pkg/msg/Name`` or ``pkg/Name`` -> (``pkg``, ``Name``)."""
    match = _TYPE_NAME.match(type_name)
    if match is None:
        raise DefinitionNotFound(f"'{type_name}' is not a message type name (package/msg/Type)")
    return match.group(1), match.group(2)


def prefixes():
    """Install prefixes to search: ``$AMENT_PREFIX_PATH`` (a sourced ROS), then this Python's (the venv)."""
    listed = [p for p in os.environ.get("AMENT_PREFIX_PATH", "").split(os.pathsep) if p]
    return [Path(p) for p in listed] + [Path(sys.prefix)]


def msg_file(package, name):
    """Path of ``<prefix>/share/<package>/msg/<name>.msg`` in the first prefix that has it."""
    for prefix in prefixes():
        path = prefix / "share" / package / "msg" / f"{name}.msg"
        if path.is_file():
            return path
    raise DefinitionNotFound(f"no {package}/msg/{name}.msg in " + ", ".join(str(p / "share") for p in prefixes()))


def field_types(text, package):
    """Complex types (``pkg/Name``) used by the fields of a ``.msg`` text, in order of appearance."""
    found = []
    for line in text.splitlines():
        line = line.split("#", 1)[0].strip()
        if not line:
            continue
        token = line.split()[0]  # constants and defaults follow the name; constants are primitives
        base = re.sub(r"\[.*\]$", "", token)  # arrays: T[], T[N], T[<=N]
        base = re.sub(r"<=\d+$", "", base)  # bounded strings: string<=N
        if base in PRIMITIVES:
            continue
        full = base if "/" in base else f"{package}/{base}"
        if full not in found:
            found.append(full)
    return found


def full_text(type_name):
    """The ``ros2msg`` schema text of a type with every dependency appended (each once)."""
    seen = set()

    def collect(package, name):
        text = msg_file(package, name).read_text(encoding="utf-8")
        parts = [text]
        for dependency in field_types(text, package):
            dep_package, dep_name = split_type(dependency)
            if (dep_package, dep_name) in seen:
                continue
            seen.add((dep_package, dep_name))
            parts.append(f"\n{SEPARATOR}\nMSG: {dep_package}/{dep_name}\n")
            parts.append(collect(dep_package, dep_name))
        return "".join(parts)

    package, name = split_type(type_name)
    seen.add((package, name))
    return collect(package, name)
