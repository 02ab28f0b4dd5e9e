# Shared definitions: the study's subjects, trials and where their recordings come from.
import json
from pathlib import Path

from exomuscle.core import layout as study
from exomuscle.core.designs import DesignRegistry
from exomuscle.core import vocabulary as vocab
from exomuscle.emg.stage import load_label
from exomuscle.recordings.markerset import is_markerset_path
from exomuscle.recordings.markerset import markerset_file as _markerset_file
from exomuscle.rsm.contracts import Decision

STUDY = config["study"]
SOURCE = config["recordings"]["source"]
TASKS = list(config["tasks"])  # the study's tasks (vocab.TASKS are all the tasks there are)
DATA_ROOT = Path(config["data_root"])
REC = f"results/recordings/{STUDY}"
KIN = f"results/kinematics/{STUDY}"
FIG = f"results/figures/{STUDY}"
MUS = f"results/muscles/{STUDY}"  # the study's validation (its E.FE subject); the reference curves are shared
MUS_FIG = f"{FIG}/muscles"
OCP_DIR = f"results/ocp/{STUDY}"
STUDY_TASK = config["ocp"]["study_weights"]["task"]
RSM = f"results/rsm/{STUDY}"
RSM_TASK = config["rsm"]["task"]
RSM_VARIANTS = [vocab.ARM_ONLY] + [vocab.variant_of("amm", c) for c in config["rsm"]["step2"]["costs"]]
# The calibration's parametrisations (results/rsm/<study>/<parametrisation>/); the first one's optimum is the
# calibrated weights (optimal_weights.csv). Every search: (parametrisation, variant).
RSM_PARAMETRISATIONS = list(config["rsm"]["parametrisation"])
RSM_CALIBRATION = RSM_PARAMETRISATIONS[0]
RSM_SEARCHES = [(p, v) for v in RSM_VARIANTS for p in RSM_PARAMETRISATIONS]
ENV = "../../envs/exomuscle.yaml"
# Committed inputs that change results: declared as inputs so that editing one reruns what reads it.
MODEL_RESOURCES = ["resources/model/upper_limb.yaml", "resources/anthropometry/de_leva_1996.csv"]
MUSCLE_RESOURCES = sorted(str(p) for p in Path("resources/muscles").glob("*.csv"))
# The design tables the OCP rules solve (results/ocp/<study>/<task>/<variant>/<design>/design.csv): the rules
# file of each stage registers the designs it writes, with their number of points (exomuscle.core.designs).
DESIGNS = DesignRegistry()


def subjects():
    """Subject id -> its config (anthropometry, marker set, calibration trials)."""
    if SOURCE == "synthetic":
        s = dict(config["subject"])
        s["markerset"] = config["recordings"]["synthetic"]["markerset"]
        return {s["id"]: s}
    return {sid: dict(s, id=sid) for sid, s in config["recordings"]["files"]["subjects"].items()}


def task_subject(task):
    return study.task_subject(config, task)


def subject_params(subject):
    """Only what calibration reads of the subject (so unrelated edits rerun nothing)."""
    s = subjects()[subject]
    out = {k: s[k] for k in ("id", "sex", "mass_kg", "height_m", "age_y", "markerset") if k in s}
    return dict(out, markerset=markerset_ref(out["markerset"]))


def recording(trial_path, window=None, units=None):
    return {"path": str(trial_path), "window_s": window, "units": units}


def calibration_trials(subject):
    """{"static": recording, "functional": recording | None} for one subject."""
    if SOURCE == "synthetic":
        return {"static": recording(f"{REC}/static.trc"), "functional": recording(f"{REC}/functional.trc")}
    s = config["recordings"]["files"]["subjects"][subject]
    out = {"static": recording(DATA_ROOT / s["static"]["file"], s["static"].get("window_s"), s.get("units")),
           "functional": None}
    if "functional" in s:
        f = s["functional"]
        out["functional"] = recording(DATA_ROOT / f["file"], f.get("window_s"), s.get("units"))
    return out


def task_trial(task):
    if SOURCE == "synthetic":
        return recording(f"{REC}/{task}.trc")
    t = config["recordings"]["files"]["tasks"][task]
    # The marker set travels with the trial: its virtual markers are built when the recording is read.
    markerset = markerset_ref(config["recordings"]["files"]["subjects"][t["subject"]]["markerset"])
    return dict(recording(DATA_ROOT / t["file"], t.get("window_s"), t.get("units")), markerset=markerset)


def truth_csv(task):
    return f"{REC}/{task}_truth.csv" if SOURCE == "synthetic" else None


def kinematics_outputs():
    subjects_used = sorted({task_subject(t) for t in TASKS})
    return ([f"{KIN}/summary.csv"] + [f"{KIN}/{t}/torques.sto" for t in TASKS]
            + [f"{KIN}/calibration/{s}/model.osim" for s in subjects_used])


def calibration_inputs(wildcards):
    """The subject's calibration trials, and the committed definitions calibration reads (edits rerun it)."""
    trials = [t["path"] for t in calibration_trials(wildcards.subject).values() if t]
    return trials + MODEL_RESOURCES + [markerset_file(subjects()[wildcards.subject]["markerset"])]


def markerset_file(ref):
    """The file a marker-set reference of the config names, declared as an input of the rules that read it
    (calibrate_subject, synthetic_recording), so editing it reruns them; inverse kinematics reads it too, and reruns
    through the calibrated model.json. A committed stem is resources/markersets/<stem>.yaml; a path (ending in .yaml
    or .yml) is relative to data_root, or absolute, and may be outside the project: it is only read."""
    if not is_markerset_path(ref):
        return f"resources/markersets/{ref}.yaml"
    return str(_markerset_file(ref, DATA_ROOT))


def markerset_ref(ref):
    """The marker set as a job is given it (params): a committed stem as it is, a path resolved against data_root
    (the job loads it with exomuscle.recordings.markerset.load_markerset; output paths never depend on it)."""
    return markerset_file(ref) if is_markerset_path(ref) else ref


def report_figures():
    return [f"{FIG}/kinematics/summary.png"] + expand(f"{FIG}/kinematics/{{task}}_angles.png", task=TASKS)


def validation_subject():
    """The subject whose calibrated model the muscle validation uses: the E.FE subject, else the first."""
    return task_subject("efe") if "efe" in TASKS else task_subject(TASKS[0])


def muscle_outputs():
    """The elbow muscles' validation (chapter 3) and the shoulder muscles' against OpenSim (muscles.smk), the study's
    whatever it is: both are geometry on committed references."""
    return [f"{MUS}/validation.csv", f"{MUS_FIG}/lengths.png", "results/muscles/shoulder/validation.csv"]


def published_tasks():
    """Task -> the joint angles its data authors published ({file, format}), for the tasks that have them (real
    data only)."""
    if SOURCE == "synthetic":
        return {}
    files = config["recordings"]["files"]["tasks"]
    return {t: files[t]["published"] for t in TASKS if "published" in files[t]}


def published_outputs():
    """The comparison with the published angles and its figure, requested by the default target (nothing when no
    task has published angles)."""
    if not published_tasks():
        return []
    return [f"{KIN}/published_comparison.csv", f"{FIG}/kinematics/published_elbow_flexion.png"]


def ocp_task_inputs(task):
    """The identified motion and model the OCP of `task` reads."""
    return {"kinematics": f"{KIN}/{task}/kinematics.csv", "torques": f"{KIN}/{task}/torques.csv",
            "thorax": f"{KIN}/{task}/thorax_pose.csv", "model": f"{KIN}/calibration/{task_subject(task)}/model.json"}


MOCO = config["moco"]
MOCO_DIR = f"results/moco/{STUDY}/{MOCO['task']}"


def moco_pricing_inputs():
    """With moco.reserves.pricing ours, MocoInverse's reserves are priced from our solve of moco.variant: its
    folder is an input (exomuscle.moco.pricing)."""
    if MOCO["reserves"].get("pricing", "ours") != "ours":
        return {}
    return {"solve": f"results/tasks/{STUDY}/{MOCO['task']}/{MOCO['variant']}"}


def moco_outputs():
    """The Moco cross-check's table (workflow/rules/moco.smk); in rule all only with moco.enabled."""
    return [f"results/tasks/{STUDY}/moco_comparison.csv"]


def ocp_build_params():
    """What building an OCP reads of the config, the same for every rule that builds and solves one, as
    `params: **ocp_build_params()` (its scripts pass p.solver, p.muscles, p.lab_up_axis, p.gravity to the
    library's build): the OCP settings except the weights and the batching (editing ocp.study_weights or
    ocp.points_per_job reruns no solve of the calibration), the muscle paths, the laboratory's up axis and
    gravity. (Snakemake compares params by value, not name: these four keep the solves of results computed
    before this function existed up to date.)"""
    return {"solver": {k: v for k, v in config["ocp"].items() if k not in ("study_weights", "points_per_job")},
            "muscles": {k: config["muscles"][k] for k in ("variant", "conditional_switch_deg")},
            "lab_up_axis": config["recordings"]["lab_up_axis"],
            "gravity": config["dynamics"]["gravity_m_s2"]}


def design_points(wildcards):
    """Number of points a design solves, known from the config before its table exists: the stage that
    registered the design says (an unregistered design is an error naming the registered ones)."""
    return DESIGNS.points(wildcards.design, config, wildcards.variant)


def ocp_batches(wildcards):
    n = -(-design_points(wildcards) // config["ocp"]["points_per_job"])
    return [f"{OCP_DIR}/{wildcards.task}/{wildcards.variant}/{wildcards.design}/batch_{b}" for b in range(n)]


def ocp_outputs():
    return [f"{OCP_DIR}/study_weights_vs_thesis.csv"]


def rsm_params(variant, parametrisation="weights"):
    """What a variant's calibration reads of the config: step 1 never sees step 2's settings (and vice versa),
    so editing one step reruns nothing of the other; the study's parametrisation never sees rsm.ratio, and the
    ratio one reads of the study's settings only those it shares (n_center, max_iterations, desirability)."""
    from exomuscle.rsm.stage import responses_of

    r = config["rsm"]
    desirability = dict(r["desirability"], responses={k: r["desirability"]["responses"][k]
                                                      for k in responses_of(variant)})
    if parametrisation == "ratio":
        q = r["ratio"]
        from exomuscle.rsm.ratio import factors_of

        ratio = {"p_T": q["p_T"], "scales": {k: q["scales"][k] for k in responses_of(variant)},
                 "targets": {k: q["targets"].get(k) for k in responses_of(variant)},
                 "indifference_pct": {k: q["indifference_pct"].get(k) for k in responses_of(variant)},
                 "limits": {f: q["limits"][f] for f in factors_of(variant)},
                 "narrow_to_decades": q["narrow_to_decades"], "levels": q["levels"]}  # step 2 starts on them
        if variant == vocab.ARM_ONLY:
            ratio = dict(ratio, r_Q=q["r_Q"])
        return {"n_center": r["n_center"], "max_iterations": r["max_iterations"], "desirability": desirability,
                "ratio": ratio}
    common = {"n_center": r["n_center"], "max_iterations": r["max_iterations"], "coding": r["coding"],
              "desirability": desirability}
    if variant == vocab.ARM_ONLY:
        return dict(common, step1=r["step1"])
    return dict(common, step2={k: r["step2"][k] for k in ("design",)})


def rsm_targets(variant, parametrisation):
    """Each response's target, against which the verification also judges a prediction (rsm.stage.agreement)."""
    from exomuscle.rsm.stage import response_targets

    return response_targets(variant, rsm_params(variant, parametrisation), parametrisation)


def rsm_design_inputs(wildcards, parametrisation):
    """Iteration 0 of step 1 reads only the config; of step 2, step 1's last decision and the p_Mu bound; a
    later iteration, the previous iteration's decision, and in the ratio search every earlier iteration's fit
    (the points they solved, which it takes instead of solving them again). (Step 2 reads step 1's decisions,
    not its summary, so that a new summary or report of step 1 reruns nothing of step 2.)"""
    i, search = int(wildcards.i), f"{RSM}/{parametrisation}/{wildcards.variant}"
    if i > 0:
        earlier = {"earlier": [f"{search}/it{j}/fit" for j in range(i)]} if parametrisation == "ratio" else {}
        return {"previous": f"{search}/it{i - 1}/decision.json", **earlier}
    if wildcards.variant == vocab.ARM_ONLY:
        return {}
    return {"step1": rsm_decisions(vocab.ARM_ONLY, parametrisation)[-1], "pmu_bound": f"{search}/pmu_bound.json"}


def rsm_pmu_search(wildcards):
    """The p_Mu bound search's exponents (rsm.step2.pmu_search); the ratio search may predict its start
    (rsm.ratio.pmu_search), the study's parametrisation tries every exponent (Table 4.6)."""
    search = dict(config["rsm"]["step2"]["pmu_search"])
    if wildcards.parametrisation == "ratio":
        search["predicted"] = config["rsm"]["ratio"]["pmu_search"] == "predicted"
    return search


def rsm_ratio_points(variant, design):
    """Points the ratio search's OCP design rsm-ratio-it<i> solves: its table's rows (written by the
    rsm_ratio_design checkpoint, which leaves out the points earlier iterations solved)."""
    from exomuscle.ocp.records import read_design

    i = int(design.rsplit("it", 1)[1])
    return len(read_design(checkpoints.rsm_ratio_design.get(variant=variant, i=i).output.ocp))


def rsm_fit_inputs(wildcards):
    """An iteration's design, space and responses; in the ratio search also the responses it took from earlier
    iterations (reused.csv) and their decisions (the spaces searched, which the update rule must not go back
    to)."""
    search = f"{RSM}/{wildcards.parametrisation}/{wildcards.variant}"
    out = {"design": f"{search}/it{wildcards.i}/design.csv", "space": f"{search}/it{wildcards.i}/space.json",
           "responses": rsm_ocp_responses(wildcards.variant, wildcards.parametrisation, f"it{wildcards.i}")}
    if wildcards.parametrisation == "ratio":
        out["reused"] = f"{search}/it{wildcards.i}/reused.csv"
        out["earlier"] = [f"{search}/it{j}/decision.json" for j in range(int(wildcards.i))]
    return out


def rsm_ocp_responses(variant, parametrisation, what):
    """responses.csv of a search's OCP design `what` ("it<i>", "verify"): rsm-it3, rsm-ratio-verify, ..."""
    from exomuscle.rsm.stage import ocp_design

    return f"{OCP_DIR}/{RSM_TASK}/{variant}/{ocp_design(parametrisation, what)}/responses.csv"


def rsm_decisions(variant, parametrisation="weights"):
    """decision.json of every iteration of a search, up to the final one (planned from the checkpoints)."""
    paths, i = [], 0
    while True:
        path = checkpoints.rsm_fit.get(parametrisation=parametrisation, variant=variant, i=i).output.decision
        paths.append(path)
        if Decision.read(path).final:
            return paths
        i += 1


def rsm_summary_inputs(wildcards, parametrisation):
    decisions = rsm_decisions(wildcards.variant, parametrisation)
    out = {"decisions": decisions, "fit": str(Path(decisions[-1]).parent / "fit")}
    from exomuscle.rsm.stage import CONFIRM

    last = Decision.read(decisions[-1])
    if last.optimum is not None and last.kind != CONFIRM:  # a confirmation's solve is the verification
        out["verification"] = rsm_ocp_responses(wildcards.variant, parametrisation, "verify")
    if wildcards.variant != vocab.ARM_ONLY:
        out["pmu_bound"] = f"{RSM}/{parametrisation}/{wildcards.variant}/pmu_bound.json"
    return out


def rsm_bbd_outputs():
    """The study's parametrisation's Box-Behnken comparisons (the ratio search has two factors in step 2)."""
    if ("weights" not in RSM_PARAMETRISATIONS or not config["rsm"]["step2"]["compare_box_behnken"]
            or config["rsm"]["step2"]["design"] == "bbd"):
        return []
    return [f"{RSM}/weights/{v}/bbd/comparison.csv" for v in RSM_VARIANTS if v != vocab.ARM_ONLY]


def rsm_outputs():
    return [f"{RSM}/optimal_weights.csv", f"{RSM}/calibration_vs_thesis.csv", f"{RSM}/parametrisation_comparison.csv"]


# --- the NSGA-II search and the weight-selection comparison (ga.smk, weights.smk) ---------------------------
GA = f"results/ga/{STUDY}"


def ga_outputs():
    return [f"{GA}/pareto_vs_thesis.csv", f"{GA}/optimum.json"] if config["ga"]["enabled"] else []


WEIGHTS_DIR = f"results/weights/{STUDY}"
RSM_METHODS = {"weights": "rsm_study", "ratio": "rsm_ratio"}  # parametrisation -> method name


def weights_comparison_inputs(wildcards):
    out = {}
    for p in config["rsm"]["parametrisation"]:
        out[f"final_{p}"] = f"{RSM}/{p}/{vocab.ARM_ONLY}/final.json"
        out[f"verification_{p}"] = f"{RSM}/{p}/{vocab.ARM_ONLY}/verification.csv"
    if config["ga"]["enabled"]:
        out.update(ga_summary=f"{GA}/summary.json", ga_optimum=f"{GA}/optimum.json",
                   ga_evaluations=f"{GA}/evaluations.csv", ga_pareto=f"{GA}/pareto.csv",
                   ga_convergence=f"{GA}/convergence.csv")
    return out


def weights_outputs():
    return [f"{WEIGHTS_DIR}/comparison.csv"]


# --- the muscle forces during the functional tasks (tasks.smk) -------------------------------------------
TASKS_DIR = f"results/tasks/{STUDY}"
FORCES = config["forces"]


def forces_variants():
    """forces.variants, each checked against where its weights come from (a clear error naming the keys)."""
    variants = list(FORCES["variants"])
    if FORCES["weights"] == "ratio" and "ratio" not in RSM_PARAMETRISATIONS:
        raise ValueError("forces.weights: ratio needs rsm.parametrisation to list ratio")
    if FORCES["weights"] in ("calibration", "ratio"):
        missing = [v for v in variants if v not in RSM_VARIANTS]
        if missing:
            raise ValueError(f"forces.variants: {', '.join(missing)} not calibrated (rsm.step2.costs calibrates "
                             f"{', '.join(RSM_VARIANTS)}); add the cost there or set forces.weights: study")
    return variants


def forces_weights_inputs(wildcards):
    if FORCES["weights"] == "calibration":
        return {"optimal_weights": f"{RSM}/optimal_weights.csv"}
    if FORCES["weights"] == "ratio":
        return {"ratio_final": f"{RSM}/ratio/{wildcards.variant}/final.json"}
    return {}


def forces_solves(task):
    return {v: f"{TASKS_DIR}/{task}/{v}" for v in forces_variants()}


def forces_outputs():
    if not FORCES["enabled"]:
        return []
    return ([f"{TASKS_DIR}/summary.csv", f"{TASKS_DIR}/comparisons.md"]
            + expand(f"{FIG}/tasks/{{task}}_elbow_torque_forces.png", task=TASKS))


# --- muscle forces against EMG (emg.smk) ---------------------------------------------------------------------
EMG = config["emg"]
EMG_DIR = f"results/tasks/{STUDY}/emg"  # the functional-task stage's folder
EMG_FIG = f"{FIG}/emg"
EMG_LOADS = [load_label(m) for m in EMG["hand_loads_kg"]]
EMG_COSTS = list(EMG["costs"])
EMG_WEIGHTS = config["forces"]["weights"] if EMG["weights"] == "forces" else EMG["weights"]
EMG_LOAD_RE = r"[0-9]+(\.[0-9]+)?"


def emg_trial():
    """The EMG recording as a trial (path, window, units, marker set): its subject's settings."""
    r = EMG["recording"]
    s = config["recordings"]["files"]["subjects"][r["subject"]]
    return dict(recording(DATA_ROOT / r["file"], r["window_s"], s.get("units")), markerset=markerset_ref(s["markerset"]))


def emg_subject_model():
    return f"{KIN}/calibration/{EMG['recording']['subject']}/model.json"


def emg_all_outputs():
    return ([f"{EMG_DIR}/comparison.csv", f"{EMG_DIR}/cocontraction.csv", f"{EMG_DIR}/comparison.md"]
            + expand(f"{EMG_FIG}/{{cost}}_envelopes_forces.png", cost=EMG_COSTS))


def emg_outputs():
    """The default target's share: nothing unless emg.enabled (the config's cross-checks vouch for the rest)."""
    return emg_all_outputs() if EMG["enabled"] else []


def emg_target(wildcards):
    """`snakemake emg` whatever emg.enabled says: a clear error when the study cannot run it."""
    subjects = config["recordings"].get("files", {}).get("subjects", {}) if SOURCE == "files" else {}
    if EMG["recording"]["subject"] not in subjects:
        raise ValueError(f"emg: the recording's subject {EMG['recording']['subject']!r} must be one of "
                         f"recordings.files.subjects in a real-data study (recordings.source: files; "
                         f"try --configfile config/public_data.yaml)")
    return emg_all_outputs()


def emg_weights_inputs(wildcards):
    if EMG_WEIGHTS == "calibration":
        return {"optimal_weights": f"{RSM}/optimal_weights.csv"}
    if EMG_WEIGHTS == "ratio":
        return {"ratio_final": f"{RSM}/ratio/amm-{wildcards.cost}/final.json"}
    return {}


def emg_solves():
    return [f"{EMG_DIR}/load_{m}/amm-{c}" for c in EMG_COSTS for m in EMG_LOADS]


# --- the reproduction summary: the report's landing page, summary.md and summary.csv ----------------------
REPORT_DIR = f"results/report/{STUDY}"
# The study's figure each of ours stands beside (tasks: E.FE's is 4.10, ES/ZC/AR 4.12-4.14; 4.11 the wrist paths).
TASK_FIGURES = {"efe": "Figure 4.10", "es": "Figure 4.12", "zc": "Figure 4.13", "ar": "Figure 4.14"}
VALIDATION_FIGURES = {"es": "Figure 5.5", "zc": "Figure 5.6", "ar": "Figure 5.7"}


def summary_sources():
    """The comparison artifacts of the stages this run has (name -> path; exomuscle.summary.stage.COLLECTORS)."""
    s = {"muscles": f"{MUS}/validation.csv", "study_weights": f"{OCP_DIR}/study_weights_vs_thesis.csv",
         "calibration": f"{RSM}/calibration_vs_thesis.csv", "weights": f"{WEIGHTS_DIR}/comparison.csv"}
    if config["ga"]["enabled"]:
        s["ga_pareto"] = f"{GA}/pareto_vs_thesis.csv"
    if FORCES["enabled"]:
        s["tasks"] = f"{TASKS_DIR}/summary.csv"
        s["task_checks"] = f"{TASKS_DIR}/checks.csv"
    if MOCO["enabled"]:
        s["moco"] = moco_outputs()[0]
    if exo_in_all():
        s["exo_fit"] = f"{EXO_DIR}/loop_closure.csv"
        if SIZING["enabled"]:
            s["exo_sizing"] = f"{EXO_DIR}/sizing.csv"
    if exo_validation_in_all():
        s["exo_validation"] = f"{EXO_DIR}/validation.csv"
    if exo_misalignment_in_all():
        s["exo_misalignment"] = f"{EXO_DIR}/misalignment_vs_thesis.csv"
    return s


def summary_figures():
    """[{chapter, path, study_counterpart, caption}]: the report's figures of this run, in the study's order."""
    f = [(3, f"{FIG}/kinematics/summary.png", "", "kinematics_summary"),
         (3, f"{MUS_FIG}/lengths.png", "Figure 3.5", "muscle_lengths"),
         (3, f"{MUS_FIG}/moment_arms.png", "Figure 3.6", "muscle_moment_arms"),
         (4, f"{FIG}/ocp/study_weights_wrist_path.png", "Figure 4.6", "ocp_wrist_path"),
         (4, f"{FIG}/ocp/study_weights_elbow_torque_forces.png", "Figure 4.10", "ocp_forces"),
         (4, f"{FIG}/weights/objective_plane.png", "Table 4.5", "weights_objective_plane"),
         (4, f"{FIG}/weights/ga_convergence.png", "", "weights_ga_convergence")]
    if FORCES["enabled"]:
        for t in TASKS:
            f += [(4, f"{FIG}/tasks/{t}_elbow_torque_forces.png", TASK_FIGURES.get(t, ""), "tasks_forces"),
                  (4, f"{FIG}/tasks/{t}_wrist_path.png", "Figure 4.11" if t != "efe" else "Figure 4.6",
                   "tasks_wrist_path")]
    if exo_in_all():
        f.append((5, f"{EXO_DIR}/device_on_arm.png", "Figure 5.4", "exo_device_on_arm"))
        if SIZING["enabled"]:
            f.append((5, f"{FIG}/exo/sizing.png", "Table 5.1", "exo_sizing"))
    if exo_validation_in_all():
        f += [(5, f"{EXO_USERS_DIR}/{s}/device_on_arm.png", "Figure 5.4", "exo_device_on_arm") for s in exo_users()]
        f += [(5, f"{FIG}/exo/validation_{t}.png", VALIDATION_FIGURES.get(t, ""), "exo_validation")
              for t in exo_validation_tasks()]
    if exo_misalignment_in_all():
        f.append((5, f"{FIG}/exo/misalignment.png", "", "exo_misalignment"))
    return [{"chapter": c, "path": p, "study_counterpart": s, "caption": f"workflow/report/{r}.rst"}
            for c, p, s, r in f]
