# Helpers shared by every rule file: paths from the config, and the list of package source
# files each rule depends on (Snakemake's code-change trigger sees only a rule's own script,
# not the modules it imports, so the modules are declared as inputs).

from pathlib import Path

RAW = config["raw_data_dir"]
RES = config["results_dir"]
SUBJECTS = list(config["subjects"])
SRC = Path(workflow.basedir) / "src" / "handrim"

# Final outputs of every stage; each rule file appends its own, `rule all` builds them all.
ALL_TARGETS = []

# Modules every stage uses (errors, atomic writers, config, report helpers).
_CORE = ["__init__.py", "errors.py", "config.py", "rulejob.py", "io", "report"]


def src(*parts, exclude=()):
    """Python files of the handrim package under the given sub-packages/modules, plus the core,
    minus the modules in ``exclude`` (e.g. a stage's plotting module for its solve rule, so that
    editing a figure does not rerun the solves)."""
    files = []
    for part in (*_CORE, *parts):
        path = SRC / part
        files.extend(sorted(path.rglob("*.py")) if path.is_dir() else [path])
    skip = {SRC / e for e in exclude}
    return [str(f) for f in files if f not in skip]


def subject_raw(subject, *parts):
    return str(Path(RAW, subject, *parts))


def subject_results(subject, *parts):
    return str(Path(RES, subject, *parts))
