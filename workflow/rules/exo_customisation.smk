# The exoskeleton's customisation (chapter 5.1): the study's device customised to the subject over the tasks'
# identified kinematics (Eq. 5.1-5.3, exomuscle.exo.customisation), checked on every frame, its brace wrenches along
# each task, the device on the subject for OpenSim and a figure of it on the arm; and the same refitted to each other
# user of exo.validation.tasks. Its paths and input functions are in exo_common.smk.


rule exo_customise:
    input:
        unpack(exo_task_inputs),
        resources=EXO_RESOURCES,
    output:
        dimensions=f"{EXO_DIR}/dimensions.csv",
        loop_closure=f"{EXO_DIR}/loop_closure.csv",
        distances=f"{EXO_DIR}/distances.csv",
        assembly=f"{EXO_DIR}/assembly.csv",
        device=f"{EXO_DIR}/device.json",
        record=f"{EXO_DIR}/customisation.json",
    params:
        exo={k: EXO[k] for k in EXO_CUSTOMISE_KEYS},
        lab_up_axis=config["recordings"]["lab_up_axis"],
        gravity=config["dynamics"]["gravity_m_s2"],
    threads: 1
    log:
        f"logs/{STUDY}/exo/customise.log",
    benchmark:
        f"benchmarks/out/{STUDY}/exo/customise.tsv"
    conda:
        ENV
    resources:
        mem_mb=2000,
        runtime=30,
    script:
        "../scripts/exo_customise.py"


# The device refitted to another user (a subject of exo.validation.tasks who did not record exo.tasks): the same
# customisation over that subject's validation tasks, with exo.users.<subject> in place of exo.customisation's
# values; the validation of those tasks reads its device.json (exo_device in exo_common.smk).
use rule exo_customise as exo_customise_user with:
    input:
        unpack(lambda w: exo_task_inputs(tasks=exo_user_tasks(w.subject), key="exo.validation.tasks")),
        resources=EXO_RESOURCES,
    output:
        dimensions=f"{EXO_USERS_DIR}/{{subject}}/dimensions.csv",
        loop_closure=f"{EXO_USERS_DIR}/{{subject}}/loop_closure.csv",
        distances=f"{EXO_USERS_DIR}/{{subject}}/distances.csv",
        assembly=f"{EXO_USERS_DIR}/{{subject}}/assembly.csv",
        device=f"{EXO_USERS_DIR}/{{subject}}/device.json",
        record=f"{EXO_USERS_DIR}/{{subject}}/customisation.json",
    params:
        exo=lambda w: exo_user_customise_params(w.subject),
        lab_up_axis=config["recordings"]["lab_up_axis"],
        gravity=config["dynamics"]["gravity_m_s2"],
    log:
        f"logs/{STUDY}/exo/users/{{subject}}_customise.log",
    benchmark:
        f"benchmarks/out/{STUDY}/exo/users/{{subject}}_customise.tsv"


rule exo_braces:
    input:
        unpack(exo_task_inputs),
        device=f"{EXO_DIR}/device.json",
    output:
        braces=f"{EXO_DIR}/braces.csv",
    params:
        tasks=EXO["tasks"],
        lab_up_axis=config["recordings"]["lab_up_axis"],
        gravity=config["dynamics"]["gravity_m_s2"],
    threads: 1
    log:
        f"logs/{STUDY}/exo/braces.log",
    benchmark:
        f"benchmarks/out/{STUDY}/exo/braces.tsv"
    conda:
        ENV
    resources:
        mem_mb=1000,
        runtime=10,
    script:
        "../scripts/exo_braces.py"


# The customised device on the subject for OpenSim 4.x (exomuscle.export.osim_device): the subject's bodies,
# joints and muscles as rule export_osim writes them, the device's links with their masses, its joints, the
# braces as WeldConstraints and the four-bar's ball cut as a PointConstraint. OpenSim 4.6 assembles it where the
# loop closure does (tests/export/test_osim_device.py).
rule exo_osim:
    localrule: True
    input:
        model=lambda w: ocp_task_inputs(EXO["tasks"][0])["model"],
        device=f"{EXO_DIR}/device.json",
        resources=MUSCLE_RESOURCES,
    output:
        osim=f"{EXO_DIR}/model_with_device.osim",
    params:
        variant=config["muscles"]["variant"],
        gravity_m_s2=config["dynamics"]["gravity_m_s2"],
    log:
        f"logs/{STUDY}/exo/osim.log",
    benchmark:
        f"benchmarks/out/{STUDY}/exo/osim.tsv"
    conda:
        ENV
    resources:
        mem_mb=500,
        runtime=5,
    script:
        "../scripts/exo_osim.py"


rule exo_figure:
    input:
        unpack(exo_task_inputs),
        device=f"{EXO_DIR}/device.json",
    output:
        figure=report(f"{EXO_DIR}/device_on_arm.png", caption="../report/exo_device_on_arm.rst",
                      category="Exoskeleton"),
    params:
        tasks=EXO["tasks"],
        figure=EXO["figure"],
        lab_up_axis=config["recordings"]["lab_up_axis"],
        gravity=config["dynamics"]["gravity_m_s2"],
    threads: 1
    log:
        f"logs/{STUDY}/exo/figure.log",
    benchmark:
        f"benchmarks/out/{STUDY}/exo/figure.tsv"
    conda:
        ENV
    resources:
        mem_mb=1000,
        runtime=10,
    script:
        "../scripts/exo_figure.py"


# The refitted device on its user's arm, as exo_figure draws the customised one.
use rule exo_figure as exo_figure_user with:
    input:
        unpack(lambda w: exo_task_inputs(tasks=exo_user_tasks(w.subject), key="exo.validation.tasks")),
        device=f"{EXO_USERS_DIR}/{{subject}}/device.json",
    output:
        figure=report(f"{EXO_USERS_DIR}/{{subject}}/device_on_arm.png", caption="../report/exo_device_on_arm.rst",
                      category="Exoskeleton", subcategory="{subject}"),
    params:
        tasks=lambda w: exo_user_tasks(w.subject),
        figure=EXO["figure"],
        lab_up_axis=config["recordings"]["lab_up_axis"],
        gravity=config["dynamics"]["gravity_m_s2"],
    log:
        f"logs/{STUDY}/exo/users/{{subject}}_figure.log",
    benchmark:
        f"benchmarks/out/{STUDY}/exo/users/{{subject}}_figure.tsv"
