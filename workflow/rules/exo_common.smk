# The exoskeleton's paths, settings and input functions for the rules files of its four stages: first what they
# share, then one section per stage, named after its rules file. They are kept out of the rules files because
# snakemake --lint flags a snakefile that mixes rules and functions.
from types import SimpleNamespace

EXO = config["exo"]
EXO_DIR = f"results/exo/{STUDY}"
EXO_RESOURCES = sorted(str(p) for p in Path("resources/exo").glob("*.csv"))
EXO_USERS_DIR = f"{EXO_DIR}/users"


def exo_in_all():
    """exo.enabled puts the stage in rule all, for a study that has every one of exo.tasks."""
    return EXO["enabled"] and all(t in TASKS for t in EXO["tasks"])


def exo_task_inputs(wildcards=None, tasks=None, key="exo.tasks"):
    """Every exo task's (or `tasks`') identified motion and model, named <task>_<kind>; refuses tasks the study lacks
    (checked only when an exo job is planned), naming `key`."""
    tasks = EXO["tasks"] if tasks is None else tasks
    missing = [t for t in tasks if t not in TASKS]
    if missing:
        raise ValueError(f"{key}: {', '.join(missing)} not in the study's tasks ({', '.join(TASKS)})")
    return {f"{t}_{k}": v for t in tasks for k, v in ocp_task_inputs(t).items()}


def exo_subject():
    """The subject exo.tasks were recorded on, to whom the device is customised (one subject: exo_customise
    refuses a mix)."""
    return task_subject(EXO["tasks"][0])


def exo_validation_tasks():
    """exo.validation.tasks, or exo.tasks where it is empty; refuses tasks the study lacks."""
    tasks = list(EXO["validation"]["tasks"] or EXO["tasks"])
    exo_task_inputs(tasks=tasks, key="exo.validation.tasks")
    return tasks


# --- the customisation (exo_customisation.smk) --------------------------------------------------------------------
EXO_CUSTOMISE_KEYS = ("tasks", "flexion_drive", "alignment", "initial_dimensions_m", "customisation")


def exo_outputs():
    """The customisation stage's artifacts (`snakemake exo`)."""
    return [f"{EXO_DIR}/{name}" for name in ("dimensions.csv", "loop_closure.csv", "distances.csv", "assembly.csv",
                                             "braces.csv", "device_on_arm.png", "model_with_device.osim")]


def exo_user_tasks(subject):
    """The validation tasks recorded on `subject`, over which the device is refitted to them."""
    tasks = [t for t in exo_validation_tasks() if task_subject(t) == subject]
    if not tasks or subject == exo_subject():
        raise ValueError(f"no refit for subject {subject!r}: it records none of exo.validation.tasks "
                         f"({', '.join(exo_validation_tasks())}), or the device is customised on it (exo.tasks)")
    return tasks


def exo_user_customise_params(subject):
    """What the refit reads: exo_customise's settings over the subject's tasks, with exo.users.<subject> in place of
    exo.customisation's values and the initial dimensions from the subject's own anthropometry."""
    exo = {k: EXO[k] for k in EXO_CUSTOMISE_KEYS}
    return dict(exo, tasks=exo_user_tasks(subject), initial_dimensions_m={},
                customisation={**exo["customisation"], **EXO["users"].get(subject, {})})


# --- the dynamic sizing (exo_sizing.smk) --------------------------------------------------------------------------
SIZING = EXO["sizing"]
SIZING_DIR = f"{EXO_DIR}/sizing"


def sizing_outputs():
    """The dynamic sizing's table, in rule all with the exo stage when exo.sizing.enabled."""
    return [f"{EXO_DIR}/sizing.csv", f"{EXO_DIR}/sizing_tasks.csv", f"{FIG}/exo/sizing.png"] if SIZING["enabled"] else []


def sizing_chain(trial):
    """The trial's config and those of the trials it derives from, bases first (what its job depends on)."""
    trials = SIZING["trials"]
    chain, name = [], trial
    while name is not None:
        if name not in trials:
            raise ValueError(f"exo.sizing: trial {name!r} is not in exo.sizing.trials ({', '.join(trials)})")
        if name in chain:
            raise ValueError(f"exo.sizing.trials: {trial!r} derives from itself through {chain}")
        chain.append(name)
        name = trials[name].get("basis")
    return {n: trials[n] for n in reversed(chain)}


def sizing_run():
    """exo.sizing.run with every basis it needs, checked; the reference must be run."""
    if SIZING["reference"] not in SIZING["run"]:
        raise ValueError(f"exo.sizing.reference {SIZING['reference']!r} is not in exo.sizing.run")
    names = []
    for trial in SIZING["run"]:
        names += [n for n in sizing_chain(trial) if n not in names]
    return names


def sizing_basis_input(wildcards):
    """A derived trial's job reads its basis trial's record."""
    basis = sizing_chain(wildcards.trial)[wildcards.trial].get("basis")
    return {"basis": f"{SIZING_DIR}/{basis}.json"} if basis else {}


def sizing_params(trial):
    """What a trial's job reads of exo.sizing: the settings, and the trials of its chain only (a change to
    another trial reruns nothing here)."""
    settings = {k: v for k, v in SIZING.items() if k not in ("enabled", "run", "reference", "user_joints", "trials")}
    return {**settings, "trials": sizing_chain(trial)}


# --- the validation with muscles (exo_validation.smk) -------------------------------------------------------------
EXO_VAL = EXO["validation"]
EXO_VAL_DIR = f"{EXO_DIR}/validation"
EXO_VAL_COSTS = list(EXO_VAL["costs"])


def costs_with_references(costs, key):
    """`costs`, each with its no-device reference among forces.variants (a clear error naming `key`; checked only
    when a job with the device is planned)."""
    missing = [c for c in costs if vocab.variant_of("amm", c) not in FORCES["variants"]]
    if missing:
        raise ValueError(f"{key}: {', '.join(missing)} need amm-<cost> in forces.variants "
                         f"(the functional-task solve without the device), which lists {', '.join(FORCES['variants'])}")
    exo_task_inputs()  # exo.tasks must be the study's
    return list(costs)


def exo_validation_costs():
    return costs_with_references(EXO_VAL_COSTS, "exo.validation.costs")


def exo_device(task):
    """The device the user of `task` wears: the customised one on exo.tasks' subject, else the refit to the task's
    own subject (rule exo_customise_user)."""
    subject = task_subject(task)
    return f"{EXO_DIR}/device.json" if subject == exo_subject() else f"{EXO_USERS_DIR}/{subject}/device.json"


def exo_validation_solve_inputs(wildcards):
    """A validation solve's task, customised device and weights (the functional-task stage's source), and with
    exo.validation.motor_torques `designed` the task's motor design (rule exo_validation_design), which a sweep
    point's misaligned device plays too."""
    exo_validation_costs()
    design = {"design": exo_validation_design(wildcards.task)} if EXO_VAL["motor_torques"] == "designed" else {}
    return {**ocp_task_inputs(wildcards.task), "device": exo_device(wildcards.task), **design,
            **forces_weights_inputs(SimpleNamespace(variant=vocab.variant_of("amm", wildcards.cost)))}


def exo_validation_design(task):
    return f"{EXO_VAL_DIR}/{task}/design"


def exo_validation_design_params():
    """What the motor design reads of exo.sizing (its weights, IPOPT's options, Q's β): the trials are not read."""
    return {"sizing": {k: SIZING[k] for k in ("weights", "ipopt", "torque_weights") if k in SIZING},
            "motors": EXO_VAL["motors"], "device_kinematics": EXO_VAL["device_kinematics"],
            "codegen": EXO_VAL["codegen"]}


def exo_users():
    """The subjects of exo.validation.tasks other than exo.tasks' one, each wearing the device refitted to them."""
    return sorted({task_subject(t) for t in exo_validation_tasks()} - {exo_subject()})


def exo_validation_outputs():
    """validation.csv, a figure per task and, for each other user, the refitted device on their arm."""
    return ([f"{EXO_DIR}/validation.csv"] + expand(f"{FIG}/exo/validation_{{task}}.png", task=exo_validation_tasks())
            + [f"{EXO_USERS_DIR}/{s}/device_on_arm.png" for s in exo_users()])


def exo_validation_in_all():
    """exo.validation.enabled puts it in rule all, for a study that has every exo task and every validation task."""
    tasks = EXO_VAL["tasks"] or EXO["tasks"]
    return exo_in_all() and EXO_VAL["enabled"] and FORCES["enabled"] and all(t in TASKS for t in tasks)


def exo_validation_params():
    """What a solve with the device reads beyond the OCP build (validation and sweep alike)."""
    return {**ocp_build_params(), "weights": FORCES["weights"], "motors": EXO_VAL["motors"],
            "motor_weight": EXO_VAL["motor_weight"], "device_kinematics": EXO_VAL["device_kinematics"],
            "study_weights": lambda w: config["ocp"]["study_weights"][vocab.variant_of("amm", w.cost)]
            if FORCES["weights"] == "study" else None}


# --- the misalignment sweep (exo_misalignment.smk): validation solves on offset devices ---------------------------
EXO_MIS = EXO["misalignment"]
EXO_MIS_DIR = f"{EXO_DIR}/misalignment"


def exo_misalignment_cases():
    """[(point, task, cost, braces)] of the sweep (exomuscle.exo.misalignment.sweep.sweep_points, for each brace model
    of exo.misalignment.braces), tasks and costs checked: the tasks among exo.tasks (one customised device), the
    costs with their no-device reference in forces.variants."""
    from exomuscle.exo.misalignment.sweep import sweep_points

    tasks = EXO_MIS["tasks"] or EXO["tasks"]
    stray = [t for t in tasks if t not in EXO["tasks"]]
    if stray:
        raise ValueError(f"exo.misalignment.tasks: {', '.join(stray)} not in exo.tasks ({', '.join(EXO['tasks'])}), "
                         f"over which the device was customised")
    costs = costs_with_references(EXO_MIS["costs"] or EXO_VAL_COSTS, "exo.misalignment.costs")
    return [(p, t, c, b) for b in EXO_MIS["braces"] for p in sweep_points(EXO_MIS) for t in tasks for c in costs]


def exo_misalignment_solve(point, task, cost, braces="rigid", crossed=None):
    """A sweep point's solve folder: with rigid braces the aligned point is the validation's own solve; the compliant
    braces' solves, the aligned one too, are under misalignment/bushing/, or with exo.misalignment.cross_starts
    (`crossed` None: the config's) the best of their cross-starts under misalignment/bushing_crossed/."""
    from exomuscle.exo.misalignment.sweep import ZERO

    if braces == "bushing":
        crossed = EXO_MIS["cross_starts"] if crossed is None else crossed
        return f"{EXO_MIS_DIR}/{'bushing_crossed' if crossed else 'bushing'}/{point.axis}/{point.name}/{task}/{cost}"
    if point.axis == ZERO:
        return f"{EXO_VAL_DIR}/{task}/{cost}"
    return f"{EXO_MIS_DIR}/{point.axis}/{point.name}/{task}/{cost}"


def exo_misalignment_device(axis, offset):
    """The device of a sweep point: the customised one when aligned, else the offset's."""
    from exomuscle.exo.misalignment.sweep import ZERO

    return f"{EXO_DIR}/device.json" if axis == ZERO else f"{EXO_MIS_DIR}/{axis}/{offset}/device.json"


def exo_misalignment_solve_inputs(wildcards):
    """A sweep solve's inputs: the validation solve's, with the offset's device in place of the customised one."""
    return {**exo_validation_solve_inputs(wildcards), "device": exo_misalignment_device(wildcards.axis,
                                                                                          wildcards.offset)}


def exo_cross_starts(wildcards):
    """label -> first-round compliant solve of every sweep point sharing a group with the point of `wildcards` (the
    aligned point shares every group), itself included: the starts of its cross-starts."""
    from exomuscle.exo.misalignment.sweep import ZERO, point_named, sweep_points

    point = point_named(wildcards.axis, wildcards.offset)
    return {f"{p.axis}/{p.name}": exo_misalignment_solve(p, wildcards.task, wildcards.cost, "bushing", crossed=False)
            for p in sweep_points(EXO_MIS) if point.axis == ZERO or p.axis in (ZERO, point.axis)}


def exo_misalignment_outputs():
    return [f"{EXO_DIR}/misalignment.csv", f"{EXO_DIR}/misalignment_vs_thesis.csv", f"{FIG}/exo/misalignment.png"]


def exo_misalignment_in_all():
    return exo_validation_in_all() and EXO_MIS["enabled"]
