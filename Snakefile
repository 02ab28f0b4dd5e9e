# exomuscle: reproduction of an upper-limb musculoskeletal study, one rule per stage (see README.md).
from exomuscle.core.config import validate

configfile: "config/config.yaml"


# Stop before any job starts when the configuration is wrong (unknown keys, types, bounds).
config.update(validate(config))


include: "workflow/rules/common.smk"
include: "workflow/rules/recordings.smk"
include: "workflow/rules/kinematics.smk"
include: "workflow/rules/muscles.smk"
include: "workflow/rules/ocp.smk"
include: "workflow/rules/rsm.smk"
include: "workflow/rules/ga.smk"
include: "workflow/rules/weights.smk"
include: "workflow/rules/tasks.smk"
include: "workflow/rules/moco.smk"
include: "workflow/rules/emg.smk"
include: "workflow/rules/exo_common.smk"
include: "workflow/rules/exo_customisation.smk"
include: "workflow/rules/exo_sizing.smk"
include: "workflow/rules/exo_validation.smk"
include: "workflow/rules/exo_misalignment.smk"
include: "workflow/rules/report.smk"


# The HTML report's landing page: the reproduction summary once rule reproduction_summary has written it (make
# reproduce does before it builds the report), else a page that says how to get it.
report: f"{REPORT_DIR}/landing.rst" if Path(f"{REPORT_DIR}/landing.rst").exists() else "workflow/report/landing.rst"


rule all:
    input:
        kinematics_outputs(),
        muscle_outputs(),
        ocp_outputs(),
        rsm_outputs(),
        ga_outputs(),
        weights_outputs(),
        forces_outputs(),
        moco_outputs() if MOCO["enabled"] else [],
        emg_outputs(),
        exo_outputs() if exo_in_all() else [],
        exo_validation_outputs() if exo_validation_in_all() else [],
        exo_misalignment_outputs() if exo_misalignment_in_all() else [],
        sizing_outputs() if exo_in_all() else [],
        report_figures(),
        published_outputs(),
        f"{REPORT_DIR}/summary.md",
    default_target: True


# One target per stage, for partial runs: `snakemake kinematics`, `snakemake muscles`, `snakemake ocp`,
# `snakemake rsm` (the weight calibration), `snakemake ga` (the NSGA-II search), `snakemake weights` (the
# weight-selection methods compared), `snakemake tasks` (the muscle forces during the functional tasks),
# `snakemake moco` (the functional-task solve beside OpenSim Moco's MocoInverse), `snakemake emg` (the box lift's
# muscle forces against its EMG, whatever emg.enabled says), `snakemake exo` (the exoskeleton customised to the
# subject, its loop closure, distances, brace wrenches and figure), `snakemake exo_validation` (the user wearing it,
# with muscles: Tables 5.2-5.3 and Figures 5.5-5.7), `snakemake exo_sizing` (its dynamic sizing, Table 5.1: one
# job per trial and sizing.csv).
rule kinematics:
    input:
        kinematics_outputs(),
        report_figures(),
        published_outputs(),


rule muscles:
    input:
        muscle_outputs(),


rule ocp:
    input:
        ocp_outputs(),


rule rsm:
    input:
        rsm_outputs(),


rule ga:
    input:
        [f"{GA}/pareto_vs_thesis.csv", f"{GA}/optimum.json"],


rule weights:
    input:
        weights_outputs(),


rule tasks:
    input:
        forces_outputs(),


rule moco:
    input:
        moco_outputs(),


rule emg:
    input:
        emg_target,


rule exo:
    input:
        exo_outputs(),


rule exo_validation:
    input:
        lambda w: exo_validation_outputs(),  # checked only when the target is asked for


rule exo_misalignment:
    input:
        exo_misalignment_outputs(),
