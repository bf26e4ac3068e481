"""What a person trying the command line meets: every ordinary mistake is one line naming the
file and what is wrong, exit status 2, no traceback; numbers mean numbers in any notation,
the same in every file and option; the help says what the tool does and lists the user's
commands before the workflow's."""

from __future__ import annotations

import argparse
import copy
from pathlib import Path

import pytest
import yaml

import granwaves
from granwaves.cli import build_parser, main
from granwaves.config import load_yaml
from granwaves.pipeline.resolve import cost_lines, plan, wall_seconds
from granwaves.pipeline.workflow_config import prepare_workflow_config, read_workflow_config
from granwaves.yamlfile import numbers_in_any_notation, parse_yaml

REPO = Path(__file__).resolve().parents[1]
TEST_CONFIG = yaml.safe_load((REPO / "config" / "test.yaml").read_text())
TEST_YAML = (REPO / "config" / "test.yaml").read_text()


def _edited(edit) -> str:
    cfg = copy.deepcopy(TEST_CONFIG)
    edit(cfg)
    return yaml.safe_dump(cfg)


def _renamed(section, old, new):
    def edit(cfg):
        target = cfg if section is None else cfg[section]
        target[new] = target.pop(old)
    return edit


# (file name, its text or bytes, argv with {f} for the file, fragments the one line holds)
BAD_INPUT = [
    ("missing.yaml", None, ["simulate", "{f}", "-o", "run.nc"], ["no such file"]),
    ("missing.yaml", None, ["check", "{f}"], ["no such file"]),
    ("notes.nc", "some notes\n", ["analyse", "{f}"], ["not a netCDF file", "a run file"]),
    ("noise.nc", bytes(range(256)) * 8, ["analyse", "{f}"], ["not a netCDF file"]),
    ("missing.nc", None, ["analyse", "{f}"], ["no such file"]),
    ("broken.yaml", "phi: [0.7\nkn: 1\n", ["check", "{f}"],
     ["line 2, column 3", "not valid YAML"]),
    ("broken.yaml", "studies: {a: 1\nb: 2\n", ["workflow-estimate", "{f}"],
     ["line 2", "not valid YAML"]),
    ("broken.yaml", "studies: {a: 1\nb: 2\n", ["workflow-progress", "{f}"],
     ["line 2", "not valid YAML"]),
    ("run.yaml", "phi: 0.78\nkn: 2e5\n", ["workflow-estimate", "{f}"],
     ["a run configuration", "not a workflow configuration"]),
    ("run.yaml", "phi: 0.78\n", ["workflow-progress", "{f}"], ["a run configuration"]),
    ("misspelt.yaml", _edited(_renamed("run_defaults", "restitution", "restitutoin")),
     ["workflow-estimate", "{f}"],
     ["invalid workflow configuration", "run_defaults.restitutoin: unknown key",
      "did you mean 'restitution'"]),
    ("section.yaml", _edited(_renamed(None, "figures", "figurs")),
     ["workflow-estimate", "{f}"], ["figurs: unknown key", "did you mean 'figures'",
                                    "figures: missing"]),
    ("axis.yaml", _edited(lambda c: c["studies"]["spontaneous"]["sweeps"][0]["axes"].update(
        phii=[0.7])), ["workflow-estimate", "{f}"], ["phii: unknown key", "did you mean 'phi'"]),
    ("type.yaml", _edited(lambda c: c["run_defaults"].update(kn="stiff")),
     ["workflow-estimate", "{f}"], ["run_defaults.kn: 'stiff'; allowed: type number"]),
    ("list.yaml", "- 1\n- 2\n", ["workflow-estimate", "{f}"], ["allowed: a workflow"]),
    ("run.yaml", "phi: 0.78\n", ["check", "{f}", "--set", "kn=[1"], ["--set", "not valid YAML"]),
    ("study.yaml", "studies: {}\nanalysis: {spectrum_blocks: two}\n",
     ["analyse", "run.nc", "--config", "{f}"], ["analysis.spectrum_blocks: invalid int value"]),
    ("study.yaml", "studies: {}\nanalysis: {omega_star_estimator: acf}\n",
     ["analyse", "run.nc", "--config", "{f}"],
     ["analysis.omega_star_estimator: invalid choice: 'acf'", "damped_oscillator"]),
    ("study.yaml", "studies: {}\nanalysis: {spectrum_block: 2}\n",
     ["analyse", "run.nc", "--config", "{f}"],
     ["analysis: ['spectrum_block'] not allowed", "'spectrum_blocks'"]),
    ("run.yaml", "phi: 0.78\n", ["analyse", "run.nc", "--config", "{f}"],
     ["not a workflow configuration"]),
]


@pytest.mark.parametrize("name, content, argv, fragments", BAD_INPUT,
                         ids=[f"{a[0]}-{n}" for n, _, a, _ in BAD_INPUT])
def test_bad_input_is_one_line_naming_the_file(tmp_path, monkeypatch, capsys, name, content,
                                               argv, fragments):
    monkeypatch.chdir(tmp_path)
    if isinstance(content, bytes):
        Path(name).write_bytes(content)
    elif content is not None:
        Path(name).write_text(content)
    argv = [a.format(f=name) for a in argv]
    assert main(argv) == 2
    captured = capsys.readouterr()
    err = captured.err
    assert err.count("\n") == 1, err
    assert err.startswith(f"granwaves {argv[0]}: ") and (name in err or "--set" in err), err
    for fragment in fragments:
        assert fragment in err, (fragment, err)
    assert "Traceback" not in err and captured.out == ""


NOTATIONS = ["1e5", "1E5", "100000", "1.0e+5", "1.0e5", "1.e5", "100000.0", "+1e5"]


@pytest.mark.parametrize("text", NOTATIONS)
def test_a_number_in_any_notation_is_that_number(text):
    assert parse_yaml(f"kn: {text}", "x")["kn"] == 1e5
    # strings in exponent notation (YAML 1.1's strings) become numbers, nothing else changes
    made = 1e5 if "e" in text.lower() else text
    assert numbers_in_any_notation({"a": [text, {"b": text}]}) == {"a": [made, {"b": made}]}
    assert numbers_in_any_notation("2e5x") == "2e5x" and numbers_in_any_notation("e5") == "e5"


@pytest.mark.parametrize("text", NOTATIONS)
def test_run_config_and_set_read_every_notation_alike(tmp_path, text):
    file = tmp_path / "run.yaml"
    file.write_text(f"kn: {text}\nn_grains: 4e2\n")
    cfg = load_yaml(str(file))
    assert cfg.kn == 1e5 and cfg.n_grains == 400 and isinstance(cfg.n_grains, int)
    (tmp_path / "plain.yaml").write_text("n_grains: 400\n")
    assert load_yaml(str(tmp_path / "plain.yaml"), [f"kn={text}"]) == cfg


@pytest.mark.parametrize("text", NOTATIONS)
def test_workflow_config_reads_every_notation_alike(tmp_path, text):
    """run_defaults, a study base and an axis: the same runs from every spelling, whether
    granwaves reads the file or Snakemake does (YAML 1.1, then the workflow's call)."""
    yaml_text = (TEST_YAML.replace("kn: 2.0e+5", f"kn: {text}")
                 .replace("restitution: [0.2]", f"restitution: [0.2]\n          kn: [{text}]"))
    assert yaml_text.count(text) >= 2
    file = tmp_path / "study.yaml"
    file.write_text(yaml_text)
    base_text = TEST_YAML.replace("kn: 2.0e+5", "kn: 100000.0").replace(
        "restitution: [0.2]", "restitution: [0.2]\n          kn: [100000.0]")
    want = [(r.study, r.path, r.values) for r in plan(parse_yaml(base_text, "x"))]
    by_granwaves = plan(read_workflow_config(file))
    by_snakemake = plan(prepare_workflow_config(yaml.safe_load(yaml_text)))
    for runs in (by_granwaves, by_snakemake):
        assert [(r.study, r.path, r.values) for r in runs] == want


def test_schema_problem_is_a_few_short_lines():
    cfg = copy.deepcopy(TEST_CONFIG)
    cfg["run_defaults"]["restitutoin"] = cfg["run_defaults"].pop("restitution")
    with pytest.raises(granwaves.errors.PlanError) as err:
        prepare_workflow_config(cfg)
    assert err.value.problems == [
        "run_defaults.restitutoin: unknown key (given 0.5) (did you mean 'restitution'?); "
        "allowed: " + ", ".join(sorted(granwaves.config.RunConfig().to_dict()))]


def test_help_opens_with_what_the_tool_does_and_lists_workflow_commands_apart(capsys):
    with pytest.raises(SystemExit) as stop:
        main(["--help"])
    assert stop.value.code == 0
    text = capsys.readouterr().out
    assert "granular shear flow" in text.split("options:")[0]
    commands, _, workflow = text.partition("workflow commands")
    assert "simulate" in commands and "analyse" in commands and "workflow-" not in commands
    parser = build_parser()
    sub = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    for name in (n for n in sub.choices if n.startswith("workflow-")):
        assert f"  {name}  " in workflow      # listed apart, one line each, and still callable
    with pytest.raises(SystemExit):
        main(["--version"])
    assert capsys.readouterr().out.strip() == f"granwaves {granwaves.__version__}"


def test_every_option_of_every_command_has_help():
    sub = next(a for a in build_parser()._actions
               if isinstance(a, argparse._SubParsersAction))
    missing = [f"{name} {a.option_strings or a.dest}" for name, p in sub.choices.items()
               for a in p._actions if not isinstance(a, argparse._HelpAction) and not a.help]
    assert not missing


def test_wall_time_is_the_greedy_schedule_of_the_runs_in_order():
    assert wall_seconds([3.0, 1.0, 1.0, 1.0], 2) == 3.0
    assert wall_seconds([1.0, 1.0, 1.0, 3.0], 2) == 4.0
    assert wall_seconds([2.0, 2.0], 1) == 4.0 and wall_seconds([], 2) == 0.0
    assert wall_seconds([1.0], 1, busy=[5.0, 2.0]) == 5.0   # two running: two slots


def test_estimate_total_line_gives_the_wall_time_with_jobs(capsys):
    runs = plan(copy.deepcopy(TEST_CONFIG))
    one, two = cost_lines(runs, 1)[-1], cost_lines(runs, 2)[-1]
    cpu_hours = float(one.split("runs")[1].split("CPU-hours")[0])
    assert f"{cpu_hours:.2f} h wall with -j1" in one
    wall_two = float(two.split("CPU-hours, ")[1].split(" h wall")[0])
    assert cpu_hours / 2 - 0.01 <= wall_two < cpu_hours and "with -j2" in two
    assert main(["workflow-estimate", "--summary", "-j", "2", str(REPO / "config/test.yaml")]) \
        == 0
    out = capsys.readouterr().out.splitlines()
    assert out[-1] == two and len(out) == 3   # spontaneous, forced, total


def test_ctrl_c_is_one_line_without_traceback(monkeypatch, capsys):
    import granwaves.analysis.commands as analyse_commands

    def interrupted(args):
        raise KeyboardInterrupt

    monkeypatch.setattr(analyse_commands, "_analyse", interrupted)
    assert main(["analyse", "run.nc"]) == 130
    err = capsys.readouterr().err
    assert err == "granwaves analyse: interrupted; rerun the same command to redo it\n"
