"""Config values given on Snakemake's command line, typed by the config schema.

`snakemake --config 'selection={positives: {set: 1}}'` parses a mapping with YAML's base loader, which
leaves every leaf a string ('1'), so the schema then refuses "'1' is not of type 'integer'". Here each
string leaf where the schema wants a number, a boolean or null is read as a YAML scalar; a leaf that
does not read as that type is left as it is, for the schema's own one-sentence refusal.
"""

from __future__ import annotations

import yaml

_TYPES = {"integer": int, "number": (int, float), "boolean": bool, "null": type(None)}


def _wanted(schema: dict) -> list[str]:
    kind = schema.get("type", [])
    return [kind] if isinstance(kind, str) else list(kind)


def coerce(value, schema: dict):
    """`value` with string leaves typed as `schema` (a JSON schema) says."""
    if isinstance(value, dict):
        props = schema.get("properties", {})
        return {k: coerce(v, props.get(k, {})) for k, v in value.items()}
    if isinstance(value, list):
        return [coerce(v, schema.get("items", {})) for v in value]
    if isinstance(value, str):
        wanted = [t for t in _wanted(schema) if t in _TYPES]
        if wanted and "string" not in _wanted(schema):
            try:
                parsed = yaml.safe_load(value)
            except yaml.YAMLError:
                return value
            for t in wanted:
                ok = isinstance(parsed, _TYPES[t]) and not (t in ("integer", "number") and isinstance(parsed, bool))
                if ok:
                    return float(parsed) if t == "number" and not isinstance(parsed, int) else parsed
        if "enum" in schema and value not in schema["enum"]:
            return value
    return value
