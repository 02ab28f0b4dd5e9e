# exomuscle: reproduction of an upper-limb musculoskeletal study, one rule per stage (see README.md).
from exomuscle.config import validate

configfile: "config/config.yaml"


# Stop before any job starts when the configuration is wrong (unknown keys, types, bounds).
config.update(validate(config))


include: "workflow/rules/common.smk"
include: "workflow/rules/recordings.smk"
include: "workflow/rules/kinematics.smk"
include: "workflow/rules/muscles_reference.smk"
include: "workflow/rules/muscles.smk"
include: "workflow/rules/report.smk"


rule all:
    input:
        kinematics_outputs(),
        muscle_outputs(),
        report_figures(),
    default_target: True
