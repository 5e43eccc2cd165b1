# Stage torque (SPEC §2): a subject's Biodex exports + literature inputs -> maximal data sets,
# fitted torque generators (params.json, read by the later stages) and torque_fits.pdf.
# The rule runs the same function as `handrim fit-torque`.

from pathlib import Path

TORQUE_OUTPUTS = ("params.json", "maximal_isokinetic.csv", "maximal_isometric.csv",
                  "isokinetic_trials.csv", "isometric_trials.csv", "torque_fits.pdf")
LITERATURE_FILES = ("passive_elbow_points.csv", "passive_parameters.csv", "torque_angle_generic.csv",
                    "isometric_maxima.csv", "torque_velocity_generic.csv")


def biodex_exports(wildcards):
    """Every non-hidden file of the subject's Biodex folder (each is read; none is skipped)."""
    folder = Path(subject_raw(wildcards.subject, "biodex"))
    if not folder.is_dir():
        return []  # the stage itself reports the missing folder, naming it
    return sorted(str(p) for p in folder.iterdir() if p.is_file() and not p.name.startswith("."))


def synthetic_markers(wildcards):
    """SYNTHETIC marker files that decide the report's banner (inputs, so adding/removing one reruns)."""
    candidates = [Path(subject_raw(wildcards.subject, "SYNTHETIC")), Path(RAW, "literature", "SYNTHETIC")]
    return [str(p) for p in candidates if p.is_file()]


rule fit_torque:
    """Maximal data sets and torque-generator fits of one subject (SPEC §2.2-2.6)."""
    input:
        biodex=biodex_exports,
        literature=[str(Path(RAW, "literature", name)) for name in LITERATURE_FILES],
        markers=synthetic_markers,
        code=src("torque"),
    output:
        params=subject_results("{subject}", "torque", "params.json"),
        maximal_isokinetic=subject_results("{subject}", "torque", "maximal_isokinetic.csv"),
        maximal_isometric=subject_results("{subject}", "torque", "maximal_isometric.csv"),
        isokinetic_trials=subject_results("{subject}", "torque", "isokinetic_trials.csv"),
        isometric_trials=subject_results("{subject}", "torque", "isometric_trials.csv"),
        pdf=report(
            subject_results("{subject}", "torque", "torque_fits.pdf"),
            caption="../report/torque_fits.rst",
            category="Torque generators",
            labels={"subject": "{subject}", "figure": "torque fits"},
        ),
    params:
        biodex_dir=lambda wildcards: subject_raw(wildcards.subject, "biodex"),
        literature_dir=str(Path(RAW, "literature")),
        settings=config["torque"],
    threads: 1
    resources:
        mem_mb=1000,
        runtime=10,
    log:
        subject_results("{subject}", "logs", "fit_torque.log"),
    script:
        "../scripts/fit_torque.py"


ALL_TARGETS.extend(subject_results(s, "torque", name) for s in SUBJECTS for name in TORQUE_OUTPUTS)
