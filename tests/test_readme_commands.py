"""Every command the README, the Snakefile's docstring and the config files show is run here, as written
(placeholders such as PATH filled in), so that a documented command that breaks fails a test.

- `snakemake ...` runs as a dry run (`--dry-run`): the real runs are the pipeline's own tests; the dry run
  still parses the command line, the config and the whole DAG; a command two documents show alike runs
  once. `--report` runs for real on the small run
  of the cart-pole study (tests/small_pipeline.py, shared with the pipeline's tests).
- `python -m ergimit ...` runs for real, in the order documented (export writes the demos learn reads),
  except the interactive ones, `record` (a window driven by a person) and `replay` (an animation): these
  are parsed by the real argument parser, and `record cartpole` is stood in for by a simulated study with
  the same subject, so that the commands after it have their folder.
- Not run: the install (`pip install`: the environment is CI's setup) and the test command itself.
"""

from __future__ import annotations

import os
import re
import shlex
import subprocess
import sys
from pathlib import Path

import pytest

from small_pipeline import ROOT, SMALL, small_run

REAL = next((p for p in (ROOT.parent / "shared" / "data" / "real-cartpole", Path("/work/shared/data/real-cartpole"))
             if p.is_dir()), None)
DOCUMENTS = ("README.md", "Snakefile", "config/config.yaml", "config/small.yaml", "config/sweep.yaml")
NOT_RUN = ("python -m pip install", "python -m pytest")
# placeholder -> value, per program (a snakemake PATH is a study to analyse, an ergimit PATH a new one)
PLACEHOLDERS = {
    "snakemake": {"PATH": "data/raw/example-real-operator", "OUT": "other-results"},
    "python": {"PATH": "imported-study", "EXPORTS": "exports", "LAB-FOLDER": "exports", "S": "R01",
               "COMMAND": "learn"},
}
INTERACTIVE = ("record", "replay")
LINKED = ("Snakefile", "workflow", "config", "profiles", "data", "docs", "environment.txt")


def documented_commands() -> list[tuple[str, str]]:
    """(document, command) in document order: README code blocks and inline `...` commands, the Snakefile
    docstring's indented lines, `#   snakemake ...` lines of the config files. Trailing comments and the
    brackets of optional parts are removed; `a && b` is two commands."""
    found = []
    for name in DOCUMENTS:
        text = (ROOT / name).read_text()
        if name == "README.md":
            lines = []
            for block in re.split(r"^```", text, flags=re.M)[1::2]:
                if block.startswith("bash"):
                    lines += block.splitlines()[1:]
            lines = [ln for ln in lines if ln.strip() and not ln.lstrip().startswith("#")]
            lines += re.findall(r"(?<!`)`((?:snakemake|python -m ergimit) [^`]+)`", text)
        elif name == "Snakefile":
            doc = text.split('"""')[1]
            lines = [ln for ln in doc.splitlines() if ln.startswith("    ") and ln.split()[0] == "snakemake"]
        else:
            lines = [ln.lstrip("# ") for ln in text.splitlines() if re.match(r"^#\s+snakemake ", ln)]
        for line in lines:
            line = re.sub(r"\s+#.*$", "", line.strip())
            line = re.sub(r"\[([^\]]*)\]", r"\1", line)
            found += [(name, part.strip()) for part in line.split("&&") if not part.strip().endswith("...")]
    return found


COMMANDS = documented_commands()


def test_the_documents_show_the_commands_this_test_expects():
    """The parser finds the commands (a parser that found none would let every document break unseen)."""
    shown = [c for _, c in COMMANDS]
    assert "snakemake sweep --profile profiles/slurm --configfile config/sweep.yaml" in shown
    assert "snakemake --cores all --config raw_dir=PATH results_dir=OUT" in shown
    assert any(c.startswith("python -m ergimit export ") for c in shown)
    assert sum(c.startswith("snakemake") for c in shown) >= 8 and len(shown) >= 20


def fill(words: list[str], program: str) -> list[str]:
    table = PLACEHOLDERS[program]
    out = []
    for w in words:
        for key, value in table.items():
            w = re.sub(rf"(?<![\w-]){key}(?![\w-])", value, w)
        out.append(w)
    return out


def exports_folder(work: Path) -> Path:
    """The lab's exports for `import-ros EXPORTS`: the real recordings, else two synthetic trials."""
    if REAL is not None:
        return REAL / "lab-folder"
    folder = work / "synthetic-exports"
    folder.mkdir()
    rows = ["%time,field.sys_time,field.theta,field.y,field.dtheta,field.dy,field.sac"]
    rows += [f"{i},{(i + 0.5) / 60},{3.14159 - 0.001 * i},0.1,0.0,0.0,0.0" for i in range(601)]
    (folder / "a.csv").write_text("\n".join(rows) + "\n")
    return folder


@pytest.fixture(scope="module")
def work(tmp_path_factory) -> Path:
    """A working directory that looks like the repository's root (links to its workflow, config, data)."""
    work = tmp_path_factory.mktemp("readme")
    for name in LINKED:
        (work / name).symlink_to(ROOT / name)
    (work / "exports").symlink_to(exports_folder(work))
    return work


def run(argv: list[str], cwd: Path, timeout: float = 600) -> subprocess.CompletedProcess:
    env = {**os.environ, "PYTHONPATH": str(ROOT) + os.pathsep + os.environ.get("PYTHONPATH", "")}
    return subprocess.run(argv, cwd=cwd, capture_output=True, text=True, timeout=timeout, env=env)


def run_snakemake(words: list[str], work: Path, tmp_path_factory) -> None:
    if "--report" in words:       # the report of a finished run: the small run's (its cart-pole study)
        done_dir = small_run(tmp_path_factory)
        out = run([sys.executable, "-m", "snakemake", "-s", str(ROOT / "Snakefile"), *words[1:], "cartpole_all",
                   "--configfile", str(SMALL), "--config", f"results_dir={done_dir / 'results'}"], cwd=done_dir)
        assert out.returncode == 0, out.stderr[-3000:]
        report = Path(words[words.index("--report") + 1])
        assert (done_dir / report).stat().st_size > 0
        return
    out = run([sys.executable, "-m", "snakemake", *words[1:], "--dry-run"], cwd=work)
    assert out.returncode == 0, out.stderr[-3000:]
    assert "Job stats" in out.stdout, out.stdout[-2000:]
    jobs = out.stdout.split("Job stats", 1)[1]
    if any(w.startswith("raw_dir=") for w in words):       # a user's study: its own analysis only
        assert "arm_" not in jobs and "validate_study" in jobs, jobs
    elif words[1] == "sweep":
        assert "sweep_summary" in jobs, jobs


def run_ergimit(words: list[str], work: Path) -> None:
    from ergimit import cli

    name = words[3]
    if name in INTERACTIVE:
        args = cli.build_parser(name).parse_args(words[3:])   # the real parser: options exist, values parse
        if name == "record" and words[4] == "cartpole" and not (work / args.out).exists():
            stand_in = run([sys.executable, "-m", "ergimit", "simulate-study", "--out", args.out, "--seed", "1",
                            "--subjects", "1", "--sets", "3", "--attempts", "2", "--duration", "2"], cwd=work)   # the three sets the recorder runs
            assert stand_in.returncode == 0, stand_in.stderr
        return
    out = run([sys.executable, *words[1:]], cwd=work)
    assert out.returncode == 0, f"{shlex.join(words)}\n{out.stdout[-1500:]}\n{out.stderr[-3000:]}"


def test_every_documented_command_runs(work, tmp_path_factory):
    ran, passed = [], set()
    for document, command in COMMANDS:
        if command.startswith(NOT_RUN):
            continue
        program = "snakemake" if command.startswith("snakemake") else "python"
        words = fill(shlex.split(command), program)
        # a snakemake command another document shows word for word is the same run (a dry run or the report
        # of the finished small run, neither of which changes the folder): it passed once, it is not run again
        if not (program == "snakemake" and tuple(words) in passed):
            try:
                if program == "snakemake":
                    run_snakemake(words, work, tmp_path_factory)
                else:
                    run_ergimit(words, work)
            except AssertionError as exc:
                raise AssertionError(f"{document}: `{command}` failed:\n{exc}") from None
            passed.add(tuple(words))
        ran.append(command)
    assert len(ran) == len(COMMANDS) - sum(c.startswith(NOT_RUN) for _, c in COMMANDS)
    assert (work / "task.json").is_file() and (work / "imported-study" / "study.yaml").is_file()
