"""Helpers of the study pipeline (no rules here): the checked config, the study folders and subjects, and
the plan read from the select_demos checkpoint: a subject's task definitions once its demonstrations are
selected (a subject short of demos gets fewer definitions, never a failed job)."""

import os
from pathlib import Path

from snakemake.exceptions import WorkflowError
from snakemake.utils import validate

from ergimit import registry
from ergimit.errors import InputError
from ergimit.study.format import read_table, subject_ids
from ergimit.study.select import EXPERT, demo_paths, read_selection

# the study's vocabulary (ergimit/registry.py): definition names, captions and figure files
SUBJECT_DEFINITION_NAMES = list(registry.DEFINITION_NAMES)
DEFINITION_PATTERN = "|".join(registry.ALL_DEFINITIONS)


def caption(key):
    """The report caption of a figure, a table (table_<name>) or a page, generated from the registry
    (python -m ergimit.registry --write-report-captions); relative to workflow/rules/."""
    return f"../report/{key}.rst"


def figure_file(key, suffix=".png"):
    """A figure's file under the results folder, as the registry names it."""
    return f"{R}/{registry.FIGURES[key].file}{suffix}"


def index_figures(parts):
    """The figures the report's index shows (of the study's parts), in the registry's order."""
    return [figure_file(f.key) for f in registry.figures_of("figures", parts)]


def check_config():
    """Validate the config against the schema (filling defaults); a broken rule is one sentence. Values
    nested in a mapping given by --config arrive as strings: they are typed by the schema first."""
    import yaml

    from ergimit.config_values import coerce

    with open(Path(workflow.basedir) / "workflow" / "schemas" / "config.schema.yaml") as fh:
        schema = yaml.safe_load(fh)
    typed = coerce(dict(config), schema)
    config.clear()
    config.update({k: v for k, v in typed.items() if not (k == "selection" and v is None)})
    try:
        validate(config, "../schemas/config.schema.yaml")
        config.setdefault("selection", None)    # null: the study's rule (the schema fills no defaults into null)
    except WorkflowError as exc:
        error = exc.__context__  # the jsonschema ValidationError that snakemake re-raised
        if not hasattr(error, "absolute_path"):
            raise
        where = ".".join(str(p) for p in error.absolute_path) or "(top level)"
        raise WorkflowError(f"config {where}: {error.message} (the rules are in "
                            f"workflow/schemas/config.schema.yaml).") from None


check_config()

R = config["results_dir"].rstrip("/")
LOGS = f"{R}/logs"
ENV = "../envs/ergimit.yaml"
SEEDS = config["reconstruction"]["seeds"]
REPLICATE_SEEDS = config["reconstruction"]["replicate_seeds"] or []   # [] or null: no replicate
if set(REPLICATE_SEEDS) & set(SEEDS):
    raise WorkflowError(f"config reconstruction.replicate_seeds: {sorted(set(REPLICATE_SEEDS) & set(SEEDS))} "
                        "also in reconstruction.seeds; the replicate must start from other perturbed starts.")
FEATURES = "--K {K} --theta-dot-max {theta_dot_max}".format(**config["features"])
if config["learning"]["representation"] == "kernel":   # the spectral default's command lines stay as they were
    FEATURES += " --representation kernel --frequencies {frequencies} --frequency-seed {frequency_seed}".format(
        **config["learning"])
    if config["learning"]["bandwidth"] is not None:
        FEATURES += " --bandwidth " + ",".join(repr(float(v)) for v in config["learning"]["bandwidth"])

for key in ("raw_dir", "expert_dir"):
    if config[key] is not None and not Path(config[key]).is_dir():
        raise WorkflowError(f"config {key}: {config[key]!r} is not a folder; give a study folder in the raw "
                            f"format (data/raw/README.md), or null to simulate one.")

# study -> its folder: given by the config, or simulated into the results (rules simulate_*)
STUDY = {"study": config["raw_dir"] or f"{R}/raw/simulated", "expert": config["expert_dir"] or f"{R}/raw/expert"}


def from_results(path):
    """`path` as seen from the results folder. Rules whose outputs record paths (validation summary,
    definitions' demo sources, calibration report) run there, so that a path inside the results is written
    relative to it and the results are byte-identical wherever they are written; a path outside (a user's
    study) is written absolute."""
    path, root = os.path.abspath(path), results_folder(None)
    return os.path.relpath(path, root) if path == root or path.startswith(root + os.sep) else path


def results_folder(wildcards):
    """The results folder, absolute: where the rules of `from_results` run."""
    return os.path.abspath(R)


def study_of(subject):
    return "expert" if subject == EXPERT else "study"


def study_dir(wildcards):
    return STUDY[study_of(wildcards.subject)]


def read_subjects():
    """The study's subjects, known when the workflow is parsed: S01..SN of the simulated study, else the
    subject column of the study's participants.csv (validate_study checks everything else first)."""
    if config["raw_dir"] is None:
        return subject_ids(config["simulation"]["subjects"])
    try:
        table = read_table(Path(config["raw_dir"]) / "participants.csv", text_columns=None)
    except InputError as exc:
        raise WorkflowError(f"config raw_dir: {exc} Check the study with python -m ergimit validate "
                            f"{config['raw_dir']}.") from None
    if "subject" not in table.columns:
        raise WorkflowError(f"{config['raw_dir']}/participants.csv: missing column 'subject'.")
    subjects = list(dict.fromkeys(table["subject"]))
    if EXPERT in subjects:
        raise WorkflowError(f"{config['raw_dir']}/participants.csv: a subject is named {EXPERT!r}, the name "
                            f"reserved for the expert demonstrations; rename it in participants.csv and trials/.")
    return subjects


SUBJECTS = read_subjects()
ALL_SUBJECTS = SUBJECTS + [EXPERT]


def selection_table(subject):
    """A subject's selection.csv. Every rule that reads a subject's plan names it as a plain input too, so
    that the job depends on the select_demos checkpoint even while its other inputs are pending."""
    return f"{R}/selection/{subject}/selection.csv"


def definitions(subject):
    """The task definitions a subject's selection allows (known once select_demos has run for it)."""
    return read_selection(checkpoints.select_demos.get(subject=subject).output.table).learnable()


def replicate_dirs(subject):
    """[the subject's replicate reconstruction folder], or [] without a definition or without a replicate."""
    return [f"{R}/replicate/reconstructions/{subject}"] if REPLICATE_SEEDS and definitions(subject) else []


def definition_files(subject):
    return [f"{R}/definitions/{subject}/{d}.json" for d in definitions(subject)]


def reconstruction_dirs(subject):
    """[the subject's reconstruction folder], or [] if it has no definition to reconstruct."""
    return [f"{R}/reconstructions/{subject}"] if definitions(subject) else []


def baseline_dirs(subject):
    """[the subject's baselines folder], or [] if it has no definition whose demos a baseline learns from."""
    from ergimit.baselines.study import training_sets

    return [f"{R}/baselines/{subject}"] if training_sets(checkpoints.select_demos.get(subject=subject).output.table) else []


def learn_arguments(wildcards, input):
    """The demos of one definition as `learn` arguments: positives, --negative N each, --uniform (negonly)."""
    plan = registry.definition_roles(wildcards.subject)
    if wildcards.definition not in plan:
        raise WorkflowError(f"no task definition {wildcards.definition!r} for subject {wildcards.subject!r}; "
                            f"it has {', '.join(plan)}.")
    table = input.table
    roles = plan[wildcards.definition]
    args = [str(p) for p in demo_paths(table, "positive")] if "positive" in roles else []
    if "negative" in roles:
        args += [a for p in demo_paths(table, "negative") for a in ("--negative", str(p))]
        if "positive" not in roles:
            args.append("--uniform")
    return " ".join(args)


def learn_arguments_from_results(wildcards, input):
    """`learn_arguments` with the demos' paths as seen from the results folder (see `from_results`)."""
    return " ".join(arg if arg.startswith("--") else from_results(arg)
                    for arg in learn_arguments(wildcards, input).split(" ") if arg)


def study_selection_rule():
    """The study's selection rule (the config's, else its study.yaml's, else the paper's), checked against
    what the study holds before any job runs: a rule it cannot follow stops the run with one sentence."""
    from ergimit.study.design import RuleError, check_design, check_rule, study_rule
    from ergimit.study.format import read_study_file

    if config["raw_dir"] is None:      # the simulated study: its sets are the config's
        study, path = {"protocol": {"sets": config["simulation"]["sets"],
                                    "attempts_per_set": config["simulation"]["attempts"]}}, "config simulation"
        labelled = None
    else:
        path = f"{config['raw_dir']}/study.yaml"
        try:
            study = read_study_file(config["raw_dir"]).config
        except InputError as exc:
            raise WorkflowError(f"config raw_dir: {exc}") from None
        labelled = study_has_labels(config["raw_dir"]) if (study.get("selection") or config["selection"] or
                                                             {}).get("rule") == "labels" else None
    try:
        check_design(study, path)
        chosen, where = study_rule(study, config["selection"], path)
        protocol = study.get("protocol") or {}
        check_rule(chosen, where, int(protocol.get("sets", 1)), int(protocol.get("attempts_per_set", 1)), path,
                   labelled)
    except RuleError as exc:
        raise WorkflowError(str(exc)) from None
    return chosen, where


def study_has_labels(folder):
    """True if any trials file of the study has a positive or negative label (read only for the labels rule)."""
    from ergimit.study.format import find_trial_files

    for paths in find_trial_files(Path(folder) / "trials").values():
        try:
            table = read_table(paths[0])
        except InputError:
            return None        # validate_study names the problem
        if "label" in table.columns and table["label"].isin(["positive", "negative"]).any():
            return True
    return False


RULE, RULE_WHERE = study_selection_rule()
EXPERT_KIND = "recorded" if config["expert_dir"] else "simulated"


def study_about():
    """What the summary says the study is: its design and selection rule, where its participants and its expert
    come from (one paragraph, from the config and study.yaml; the simulated study's is the config's)."""
    from ergimit.study.design import describe
    from ergimit.study.format import read_study_file

    if config["raw_dir"] is None:
        study = {"protocol": {"sets": config["simulation"]["sets"]},
                 "design": {"participants": f"{config['simulation']['subjects']} simulated novice operators "
                                            f"(ergimit's model, calibrated against a real operator), not people"}}
    else:
        study = read_study_file(config["raw_dir"]).config
        study.setdefault("design", {}).setdefault("participants", "the study folder's recorded participants")
    expert = ("The expert is simulated: an optimal controller's demonstrations." if EXPERT_KIND == "simulated"
              else f"The expert's demonstrations are recorded ({config['expert_dir']}).")
    return f"{describe(study, RULE, RULE_WHERE)} {expert}"


STUDY_ABOUT = study_about()


def selection_arguments(wildcards):
    """The study's rule as `select` options; the expert's demonstrations are always its labelled ones."""
    r = RULE
    if wildcards.subject == EXPERT:
        return "--rule labels --positives 3 --negatives 3"
    return (f"--rule {r.kind} --positive-set {r.positive_set} --positives {r.positives} --negative-set "
            f"{r.negative_set} --negatives {r.negatives}" + ("" if r.require_success else " --allow-unsuccessful-positives"))


def sac_arguments():
    sac = config["reconstruction"]["sac"]
    return ("--sac " + " ".join(f"{k}={v}" for k, v in sorted(sac.items()))) if sac else ""



# --- parameter sweep (workflow/rules/sweep.smk): a Paramspace over config sweep.table, or None
def read_sweep():
    if config["sweep"]["table"] is None:
        return None
    from snakemake.utils import Paramspace

    from ergimit.control.sac import SACConfig
    from ergimit.errors import InputError
    from ergimit.sweep import complete_table, read_sweep_table

    sac = {**SACConfig().to_dict(), **config["reconstruction"]["sac"]}
    defaults = {"K": config["features"]["K"], "horizon": sac["horizon"], "q": sac["q"],
                "negative_weight": config["learning"]["negative_weight"]}
    try:
        return Paramspace(complete_table(read_sweep_table(config["sweep"]["table"]), defaults))
    except InputError as exc:
        raise WorkflowError(f"config sweep.table: {exc}") from None


SWEEP = read_sweep()
SWEEP_SUBJECTS = SUBJECTS[: config["sweep"]["subjects"]]


def sweep_definition_files(wildcards):
    prefix = f"{R}/sweep/{SWEEP.wildcard_pattern}".format(**wildcards)
    return [f"{prefix}/definitions/{wildcards.subject}/{d}.json" for d in definitions(wildcards.subject)]


def sweep_reconstruction_dirs(wildcards):
    prefix = f"{R}/sweep/{SWEEP.wildcard_pattern}".format(**wildcards)
    return [f"{prefix}/reconstructions/{s}" for s in SWEEP_SUBJECTS if definitions(s)]


def sweep_sac_arguments(wildcards):
    sac = {**config["reconstruction"]["sac"], "q": wildcards.q, "horizon": wildcards.horizon}
    return "--sac " + " ".join(f"{k}={v}" for k, v in sorted(sac.items()))


# --- reports (workflow/rules/report.smk)
def stats_tables(wildcards=None):
    """Every CSV table written into results/stats/ by this run (the index shows each one); the replicate's
    only with a replicate, the arm's only for the embedded study."""
    skip = ([f"{R}/stats/replicate/"] if not REPLICATE_SEEDS else []) + ([f"{R}/stats/arm"] if config["raw_dir"] else [])
    return sorted({str(f) for r in workflow.rules for f in r.output
                   if str(f).startswith(f"{R}/stats/") and str(f).endswith(".csv") and "{" not in str(f)
                   and not any(str(f).startswith(s) for s in skip)})


REPLICATE_TABLES = ({"replicate_comparisons": f"{R}/stats/replicate/comparisons.csv",
                     "replicate_noninferiority": f"{R}/stats/replicate/noninferiority.csv",
                     "replicate_runs": f"{R}/stats/replicate/runs.csv"} if REPLICATE_SEEDS else {})


CALIBRATION = [f"{R}/calibration"] if config["raw_dir"] is None else []
CALIBRATION_ARG = f"--calibration {R}/calibration" if CALIBRATION else ""
GAP = config["report"]["gap_tolerance_s"]
