# Shared definitions: the study's subjects, trials and where their recordings come from.
from pathlib import Path

STUDY = config["study"]
SOURCE = config["recordings"]["source"]
TASKS = list(config["tasks"])
DATA_ROOT = Path(config["data_root"])
REC = f"results/recordings/{STUDY}"
KIN = f"results/kinematics/{STUDY}"
FIG = f"results/figures/{STUDY}"
MUS = "results/muscles"  # the validation of the configured study (its E.FE subject); see muscles.smk
MUS_FIG = f"{FIG}/muscles"
ENV = "../../envs/exomuscle.yaml"


def subjects():
    """Subject id -> its config (anthropometry, marker set, calibration trials)."""
    if SOURCE == "synthetic":
        s = dict(config["subject"])
        s["markerset"] = config["recordings"]["synthetic"]["markerset"]
        return {s["id"]: s}
    return {sid: dict(s, id=sid) for sid, s in config["recordings"]["files"]["subjects"].items()}


def task_subject(task):
    if SOURCE == "synthetic":
        return config["subject"]["id"]
    return config["recordings"]["files"]["tasks"][task]["subject"]


def subject_params(subject):
    """Only what calibration reads of the subject (so unrelated edits rerun nothing)."""
    s = subjects()[subject]
    return {k: s[k] for k in ("id", "sex", "mass_kg", "height_m", "age_y", "markerset") if k in s}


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
    markerset = config["recordings"]["files"]["subjects"][t["subject"]]["markerset"]
    return dict(recording(DATA_ROOT / t["file"], t.get("window_s"), t.get("units")), markerset=markerset)


def truth_csv(task):
    return f"{REC}/{task}_truth.csv" if SOURCE == "synthetic" else None


def kinematics_outputs():
    return [f"{KIN}/summary.csv"] + [f"{KIN}/{t}/torques.sto" for t in TASKS]


def calibration_inputs(wildcards):
    return [t["path"] for t in calibration_trials(wildcards.subject).values() if t]


def report_figures():
    return [f"{FIG}/kinematics/summary.png"] + expand(f"{FIG}/kinematics/{{task}}_angles.png", task=TASKS)


def validation_subject():
    """The subject whose calibrated model the muscle validation uses: the E.FE subject, else the first."""
    return task_subject("efe") if "efe" in TASKS else task_subject(TASKS[0])


def muscle_outputs():
    return [f"{MUS}/validation.csv", f"{MUS_FIG}/lengths.png"]
