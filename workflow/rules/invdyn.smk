# Stage invdyn (SPEC §6, thesis §3.3): the subject's reference push (raw_data/{subject}/push/) +
# the identified 2D BSIPs of stage bsip -> 2D open-chain inverse dynamics in the cambered wheel
# plane compared with the lab's 3D joint torques (torques.csv, metrics.csv, push_window.json,
# invdyn_validation.pdf) and the clean planar push (push_2d.csv) that stage predictive reads.
# The rule runs the same function as `handrim validate-invdyn`.

from pathlib import Path

INVDYN_OUTPUTS = ("torques.csv", "metrics.csv", "push_window.json", "push_2d.csv", "invdyn_validation.pdf")


def push_files(wildcards):
    """The push manifest and every table in the push folder (each one is read or checked)."""
    folder = Path(subject_raw(wildcards.subject, "push"))
    if not folder.is_dir():
        return [str(folder / "push.yaml")]  # missing: Snakemake names the file the stage needs
    return sorted(str(p) for p in folder.iterdir()
                  if p.is_file() and (p.name == "push.yaml" or p.suffix == ".csv"))


def invdyn_synthetic_marker(wildcards):
    """The subject's SYNTHETIC marker (decides the report's banner), if present."""
    marker = Path(subject_raw(wildcards.subject, "SYNTHETIC"))
    return [str(marker)] if marker.is_file() else []


rule validate_invdyn:
    """Inverse-dynamics validation of the 2D projected model for one subject (SPEC §6)."""
    input:
        push=push_files,
        bsip_2d=subject_results("{subject}", "bsip", "bsip_2d.csv"),
        bsip_3d=subject_raw("{subject}", "bsip_3d.csv"),
        session=subject_raw("{subject}", "session.yaml"),
        markers=invdyn_synthetic_marker,
        code=src("invdyn", "models", "bsip/io.py"),
    output:
        torques=subject_results("{subject}", "invdyn", "torques.csv"),
        metrics=subject_results("{subject}", "invdyn", "metrics.csv"),
        window=subject_results("{subject}", "invdyn", "push_window.json"),
        push_2d=subject_results("{subject}", "invdyn", "push_2d.csv"),
        pdf=report(
            subject_results("{subject}", "invdyn", "invdyn_validation.pdf"),
            caption="../report/invdyn.rst",
            category="Inverse dynamics",
            labels={"subject": "{subject}", "figure": "inverse-dynamics validation"},
        ),
    params:
        push_dir=lambda wildcards: subject_raw(wildcards.subject, "push"),
        settings=config["invdyn"],
    log:
        subject_results("{subject}", "logs", "validate_invdyn.log"),
    threads: 1
    resources:
        mem_mb=1000,
        runtime=10,
    script:
        "../scripts/validate_invdyn.py"


ALL_TARGETS.extend(subject_results(s, "invdyn", name) for s in SUBJECTS for name in INVDYN_OUTPUTS)
