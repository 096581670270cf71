"""Fast checks of the cluster layer (profiles/, .ci/slurm/) that need no SLURM: the profiles say what
CI relies on and parse in Snakemake, per-rule resources name real rules, the toy workflow and the
table comparison behave. The real-cluster proof is .ci/slurm/run_ci_step.sh."""

from __future__ import annotations

import importlib.util
import re
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

ROOT = Path(__file__).resolve().parents[1]
SLURM_PROFILE = ROOT / "profiles" / "slurm" / "config.yaml"
DEFAULT_PROFILE = ROOT / "profiles" / "default" / "config.yaml"
TOY = ROOT / ".ci" / "slurm" / "toy"
PIPELINE_SNAKEFILES = [ROOT / "workflow" / "Snakefile", ROOT / "Snakefile"]
PIPELINE_CONFIG = ROOT / "config" / "small.yaml"


def load(path: Path) -> dict:
    data = yaml.safe_load(path.read_text())
    assert isinstance(data, dict), f"{path} is not a YAML mapping"
    return data


def snakemake(*args: str, cwd: Path = ROOT) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "snakemake", *args], cwd=cwd, capture_output=True,
                          text=True, timeout=120)


def resource_rule_names() -> set[str]:
    """Rule names of set-resources, including the commented template kept for sizing later."""
    text = SLURM_PROFILE.read_text()
    names = set(load(SLURM_PROFILE).get("set-resources") or {})
    block = text.split("\nset-resources:", 1)[1]
    names |= set(re.findall(r"^#\s+(\w+):\s*\{", block, flags=re.M))
    return names


def test_slurm_profile_has_what_ci_relies_on():
    profile = load(SLURM_PROFILE)
    assert profile["executor"] == "slurm"
    assert profile["slurm-status-command"] == "squeue"  # sacct never finishes without accounting
    assert 1 <= profile["slurm-init-seconds-before-status-checks"] <= 10
    assert profile["jobs"] >= 1 and profile["latency-wait"] >= 0
    assert {"runtime", "mem_mb", "cpus_per_task"} <= set(profile["default-resources"])
    # no partition: the cluster's default one, unless the user names one (--default-resources slurm_partition=)
    assert "slurm_partition" not in profile["default-resources"]
    per_rule = profile.get("set-resources")
    # `{}` becomes an empty --set-resources, which Snakemake's parser rejects: null or rule -> mapping.
    assert per_rule is None or (per_rule and all(isinstance(v, dict) for v in per_rule.values()))


def test_default_profile_is_local_and_does_not_override_the_cluster_profile():
    profile = load(DEFAULT_PROFILE)
    assert profile["cores"] == "all"
    assert profile["printshellcmds"] is True and profile["keep-going"] is False
    assert profile["rerun-incomplete"] is True and profile["latency-wait"] >= 0
    # profiles/default is also loaded beside --profile profiles/slurm and wins on the keys it sets.
    clashing = {"executor", "jobs", "default-resources", "set-resources"} | {k for k in profile if k.startswith("slurm-")}
    assert not clashing & set(profile)
    cluster = load(SLURM_PROFILE)
    assert {k: profile[k] for k in profile if k in cluster} == {k: cluster[k] for k in profile if k in cluster}


def test_resource_template_names_the_pipeline_rules():
    assert resource_rule_names() >= {"simulate_study", "validate_study", "select_demos", "learn", "reconstruct",
                                     "evaluate", "stats", "figures", "report_index"}


def test_set_resources_names_are_rules_of_the_snakefile(tmp_path):
    snakefile = next((p for p in PIPELINE_SNAKEFILES if p.is_file()), None)
    if snakefile is None:
        pytest.skip("the pipeline Snakefile (workflow/Snakefile or Snakefile) does not exist yet")
    # with the sweep's config too, so that the sweep's rules (defined only when a sweep is asked for) exist
    sweep = tmp_path / "sweep.yaml"
    sweep.write_text(f"sweep: {{table: {ROOT / 'config' / 'sweep.tsv'}}}\n")
    config = ["--configfile", str(PIPELINE_CONFIG), str(sweep)]
    out = snakemake("-s", str(snakefile), "--list-rules", "--directory", str(tmp_path), *config)
    assert out.returncode == 0, out.stderr
    rules = set(out.stdout.split())
    assert resource_rule_names() <= rules, f"not rules of {snakefile}: {sorted(resource_rule_names() - rules)}"


def test_snakemake_accepts_both_profiles_together(tmp_path):
    out = snakemake("-s", str(TOY / "Snakefile"), "--profile", "profiles/slurm", "--dry-run",
                    "--directory", str(tmp_path), "--configfile", str(TOY / "config.yaml"))
    assert out.returncode == 0, out.stderr
    assert "workflow specific profile profiles/default" in out.stderr


def test_toy_workflow_runs_and_its_failing_rule_fails(tmp_path):
    common = ["-s", str(TOY / "Snakefile"), "--cores", "1", "--directory", str(tmp_path),
              "--configfile", str(TOY / "config.yaml")]
    ok = snakemake(*common, "--config", f"results_dir={tmp_path / 'ok'}")
    assert ok.returncode == 0, ok.stderr
    assert (tmp_path / "ok" / "total.csv").read_text() == "total\n30\n"  # 1 + 4 + 9 + 16
    bad = snakemake(*common, "--config", "fail=true", f"results_dir={tmp_path / 'bad'}")
    assert bad.returncode != 0
    assert "Error in rule deliberate_failure" in bad.stdout + bad.stderr


@pytest.fixture(scope="module")
def compare_tables():
    spec = importlib.util.spec_from_file_location("compare_tables", ROOT / ".ci" / "slurm" / "compare_tables.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def write(root: Path, files: dict[str, str]) -> Path:
    for rel, text in files.items():
        (root / rel).parent.mkdir(parents=True, exist_ok=True)
        (root / rel).write_text(text)
    return root


def test_compare_tables_passes_identical_and_lists_what_differs(tmp_path, compare_tables, capsys):
    tables = {"metrics.csv": "a,b\n1,2\n", "stats/comparisons.csv": "x\n0.5\n", "fig.png": "not a table"}
    a = write(tmp_path / "a", tables)
    b = write(tmp_path / "b", tables | {"fig.png": "other bytes"})
    required = ["--require", "metrics.csv", "--require", "stats/comparisons.csv"]
    assert compare_tables.main([str(a), str(b), *required]) == 0

    (b / "stats" / "comparisons.csv").write_text("x\n0.50\n")
    (b / "extra.tsv").write_text("only here\n")
    assert compare_tables.main([str(a), str(b), *required]) == 1
    flagged = [line for line in capsys.readouterr().out.splitlines() if line.startswith(("DIFFERS", "MISSING"))]
    assert flagged == ["DIFFERS   stats/comparisons.csv", f"MISSING   extra.tsv in {a}"]


def test_compare_tables_fails_on_missing_required_or_empty(tmp_path, compare_tables):
    a = write(tmp_path / "a", {"other.csv": "1\n"})
    b = write(tmp_path / "b", {"other.csv": "1\n"})
    assert compare_tables.main([str(a), str(b), "--require", "metrics.csv"]) == 1
    assert compare_tables.main([str(tmp_path / "a" / "none"), str(b)]) == 2
    (tmp_path / "e1").mkdir(), (tmp_path / "e2").mkdir()
    assert compare_tables.main([str(tmp_path / "e1"), str(tmp_path / "e2")]) == 1


@pytest.mark.parametrize("script", ["up.sh", "down.sh", "run_ci_step.sh"])
def test_cluster_scripts_are_valid_bash(script):
    out = subprocess.run(["bash", "-n", str(ROOT / ".ci" / "slurm" / script)], capture_output=True, text=True)
    assert out.returncode == 0, out.stderr
