"""Where a file differs from its spec: the checker (`granwaves check`, the tests)."""

from __future__ import annotations

from granwaves.contract.build import variable_attrs
from granwaves.contract.records import FileSpec


def check(ds, spec: FileSpec) -> list[str]:
    """Where the Dataset `ds` differs from `spec`: one message per missing, undeclared or
    mismatched name (dims, coordinate or not, units, long_name, variable attributes); []
    when it matches."""
    declared = spec.variable_entries()
    coords = set(spec.coordinate_names())
    problems = []
    names = set(ds.variables)
    for name, e in declared.items():
        if name not in names:
            if not e.optional:
                problems.append(f"{name}: missing")
            continue
        v = ds[name]
        want = variable_attrs(e, name in coords)
        if tuple(v.dims) != e.dims:
            problems.append(f"{name}: dims {tuple(v.dims)}; contract {e.dims}")
        if (name in ds.coords) != (name in coords):
            problems.append(f"{name}: {'a' if name in ds.coords else 'not a'} coordinate; "
                            f"contract: {'a' if name in coords else 'not a'} coordinate")
        for key, value in want.items():
            got = v.attrs.get(key)
            got = tuple(got.tolist()) if hasattr(got, "tolist") else got
            value = tuple(value) if isinstance(value, tuple) else value
            if got != value and not (key == "long_name" and _matches_template(got, value)):
                problems.append(f"{name}.{key}: {got!r}; contract {value!r}")
        if set(v.attrs) != {*want, *e.extra_attrs}:
            problems.append(f"{name}: attributes {sorted(v.attrs)}; contract "
                            f"{sorted({*want, *e.extra_attrs})}")
    problems += [f"{n}: not in the contract" for n in sorted(names - set(declared))]
    if spec.attributes_elsewhere:
        return problems
    attrs = spec.attribute_entries()
    problems += [f"attribute {n}: missing" for n in attrs if n not in ds.attrs]
    problems += [f"attribute {n}: not in the contract" for n in ds.attrs if n not in attrs]
    return problems


def _matches_template(text, template: str) -> bool:
    """A long_name with a <placeholder> (e.g. the estimator chosen) matches any text
    there."""
    if not isinstance(text, str) or "<" not in template:
        return False
    head, _, rest = template.partition("<")
    tail = rest.partition(">")[2]
    return text.startswith(head) and text.endswith(tail)
