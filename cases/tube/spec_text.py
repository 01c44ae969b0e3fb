"""The sections spec of the case as TOML text (the file a user would write)."""

from __future__ import annotations


def _value(v) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, str):
        return f'"{v}"'
    if isinstance(v, list):
        return "[" + ", ".join(_value(x) for x in v) + "]"
    if isinstance(v, dict):
        return "{" + ", ".join(f"{k} = {_value(x)}" for k, x in v.items()) + "}"
    return repr(v)


def _table(header: str, table: dict) -> list[str]:
    return [header] + [f"{k} = {_value(v)}" for k, v in table.items()] + [""]


def to_toml(spec: dict) -> str:
    """TOML text of a sections spec dict (tables, one array of tables, inline tables)."""
    lines = _table("[mesh]", spec["mesh"])
    for s in spec["section"]:
        lines += _table("[[section]]", s)
    for name, t in spec.get("interface", {}).items():
        lines += _table(f"[interface.{name}]", t)
    if "output" in spec:
        lines += _table("[output]", spec["output"])
    return "\n".join(lines)
