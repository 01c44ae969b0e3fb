"""Command line: ``python -m meshes <name> --out FILE [--param value ...]``.

Every keyword parameter of ``meshes.<name>.build`` becomes an option (``n_sections`` →
``--n-sections``); the summary is printed as JSON. A thin wrapper: the builders hold the logic.
"""

from __future__ import annotations

import argparse
import dataclasses
import importlib
import inspect
import json
import sys
import typing
from pathlib import Path

from dynamics.exceptions import MeshError
from meshes import GEOMETRIES


def _parser_for(name: str, build) -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog=f"python -m meshes {name}", description=build.__doc__)
    parser.add_argument("--out", type=Path, required=True, help="output .msh file")
    hints = typing.get_type_hints(build)
    for param in inspect.signature(build).parameters.values():
        if param.kind is not inspect.Parameter.KEYWORD_ONLY:
            continue
        flag = "--" + param.name.replace("_", "-")
        hint = hints.get(param.name)
        if hint is bool:
            parser.add_argument(flag, action=argparse.BooleanOptionalAction, default=param.default)
        elif _is_sequence(hint):
            parser.add_argument(flag, type=int, nargs=3, default=param.default)
        else:
            parser.add_argument(flag, type=_scalar_type(hint), default=param.default)
    return parser


def _is_sequence(hint) -> bool:
    return any(getattr(a, "__origin__", None) is not None for a in typing.get_args(hint))


def _scalar_type(hint):
    for candidate in (int, float):
        if hint is candidate or candidate in typing.get_args(hint):
            return candidate
    return str


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    if not argv or argv[0] not in GEOMETRIES:
        sys.stderr.write(f"usage: python -m meshes {{{','.join(GEOMETRIES)}}} --out FILE ...\n")
        return 2
    name, rest = argv[0], argv[1:]
    build = importlib.import_module(f"meshes.{name}").build
    options = vars(_parser_for(name, build).parse_args(rest))
    out = options.pop("out")
    try:
        info = build(out, **options)
    except MeshError as error:
        sys.stderr.write(f"error: {error}\n")
        return 1
    summary = {field.name: getattr(info, field.name) for field in dataclasses.fields(info)}
    summary.update(path=str(info.path), groups=dict(info.groups), measures=dict(info.measures))
    json.dump(summary, sys.stdout, indent=1)
    sys.stdout.write("\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
