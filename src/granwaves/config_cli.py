"""`granwaves schema` (JSON schema of a run), `granwaves check CONFIG` (validate one) and
`granwaves contract --markdown` (docs/run-file.md, rendered from granwaves.contract)."""

from __future__ import annotations

import json
import sys


def register(sub) -> None:
    p = sub.add_parser("schema", help="print the JSON schema of a run configuration")
    p.set_defaults(func=_schema)
    p = sub.add_parser("check", help="validate a run config and print it fully resolved, "
                       "with its time step and expected cost")
    p.add_argument("config", help="YAML run configuration")
    p.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                   help="override one parameter (value parsed as YAML); repeatable")
    p.set_defaults(func=_check)
    p = sub.add_parser("contract", help="print the run file's and the datasets' contract "
                       "(granwaves.contract) as docs/run-file.md")
    p.add_argument("--markdown", action="store_true",
                   help="as Markdown (the default): granwaves contract --markdown > "
                        "docs/run-file.md")
    p.set_defaults(func=_contract)


def _schema(args) -> int:
    from granwaves.config import json_schema

    print(json.dumps(json_schema(), indent=2))
    return 0


def _check(args) -> int:
    from granwaves.config import load_yaml
    from granwaves.pipeline.resolve import cpu_seconds, ns_per_particle_step, particle_steps

    cfg = load_yaml(args.config, args.set)
    print(json.dumps(cfg.to_dict(), indent=2, sort_keys=True))
    print(f"# time step {cfg.time_step:.6g} (t_c of the lightest pair {cfg.contact_duration:.6g})")
    seconds = cpu_seconds(cfg)
    print(f"# expected cost {seconds / 3600:.3g} CPU-hours ({seconds / 60:.3g} min): "
          f"{particle_steps(cfg):.3g} particle-steps at {ns_per_particle_step(cfg):.1f} ns "
          "each, the rate measured for two runs side by side on a 2-core machine "
          "(granwaves workflow-estimate prices a whole study)")
    return 0


def _contract(args) -> int:
    from granwaves.contract.render import render_markdown

    sys.stdout.write(render_markdown())
    return 0
