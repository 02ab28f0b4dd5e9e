# Muscle forces against EMG (beyond the study): the recording's subject calibrated like any other (rule
# calibrate_subject), its window identified, then per hand load the loaded model, its inverse dynamics and one
# solve per cost (exomuscle.tasks.stage.solve_task), the envelopes at the kinematics' times, the comparison and
# one figure per cost. Everything under results/tasks/<study>/emg/ (figures under results/figures/<study>/emg/);
# the paths and input functions are in common.smk.


rule emg_identify:
    input:
        trial=lambda w: emg_trial()["path"],
        model=emg_subject_model(),
    output:
        q_raw=f"{EMG_DIR}/kinematics/q_raw.csv",
        residuals=f"{EMG_DIR}/kinematics/marker_residuals.csv",
        thorax=f"{EMG_DIR}/kinematics/thorax_pose.csv",
        gaps=f"{EMG_DIR}/kinematics/gaps.csv",
    params:
        trial=lambda w: emg_trial(),
        ik=config["kinematics"]["ik"],
    log:
        f"logs/{STUDY}/emg/identify.log",
    benchmark:
        f"benchmarks/out/{STUDY}/emg/identify.tsv"
    conda:
        ENV
    resources:
        mem_mb=1500,
        runtime=20,
    script:
        "../scripts/emg_identify.py"


rule emg_load_model:
    input:
        model=emg_subject_model(),
    output:
        model=f"{EMG_DIR}/load_{{load}}/model.json",
    params:
        grip_markers=EMG["grip_markers"],
    wildcard_constraints:
        load=EMG_LOAD_RE,
    log:
        f"logs/{STUDY}/emg/load_{{load}}_model.log",
    benchmark:
        f"benchmarks/out/{STUDY}/emg/load_{{load}}_model.tsv"
    conda:
        ENV
    resources:
        mem_mb=500,
        runtime=5,
    script:
        "../scripts/emg_load_model.py"


rule emg_dynamics:
    input:
        q_raw=f"{EMG_DIR}/kinematics/q_raw.csv",
        thorax=f"{EMG_DIR}/kinematics/thorax_pose.csv",
        model=f"{EMG_DIR}/load_{{load}}/model.json",
    output:
        kinematics=f"{EMG_DIR}/load_{{load}}/kinematics.csv",
        mot=f"{EMG_DIR}/load_{{load}}/q.mot",
        torques=f"{EMG_DIR}/load_{{load}}/torques.csv",
        sto=f"{EMG_DIR}/load_{{load}}/torques.sto",
    params:
        filter=config["kinematics"]["filter"],
        dynamics=config["dynamics"],
        lab_up_axis=config["recordings"]["lab_up_axis"],
    wildcard_constraints:
        load=EMG_LOAD_RE,
    log:
        f"logs/{STUDY}/emg/load_{{load}}_dynamics.log",
    benchmark:
        f"benchmarks/out/{STUDY}/emg/load_{{load}}_dynamics.tsv"
    conda:
        ENV
    resources:
        mem_mb=1000,
        runtime=5,
    script:
        "../scripts/inverse_dynamics.py"


rule emg_solve:
    input:
        unpack(emg_weights_inputs),
        kinematics=f"{EMG_DIR}/load_{{load}}/kinematics.csv",
        torques=f"{EMG_DIR}/load_{{load}}/torques.csv",
        unloaded_torques=f"{EMG_DIR}/load_0/torques.csv",
        thorax=f"{EMG_DIR}/kinematics/thorax_pose.csv",
        model=f"{EMG_DIR}/load_{{load}}/model.json",
        resources=MUSCLE_RESOURCES,
    output:
        solve=directory(f"{EMG_DIR}/load_{{load}}/amm-{{cost}}"),
    params:
        **ocp_build_params(),
        weights=EMG_WEIGHTS,
        tracking=EMG["tracking"],
        study_weights=lambda w: config["ocp"]["study_weights"][f"amm-{w.cost}"] if EMG_WEIGHTS == "study" else None,
    wildcard_constraints:
        load=EMG_LOAD_RE,
        cost=vocab.wildcard(vocab.COSTS),
    threads: 1
    log:
        f"logs/{STUDY}/emg/load_{{load}}_amm-{{cost}}.log",
    benchmark:
        f"benchmarks/out/{STUDY}/emg/load_{{load}}_amm-{{cost}}.tsv"
    conda:
        ENV
    resources:
        mem_mb=3000,
        runtime=30,
    script:
        "../scripts/emg_solve.py"


rule emg_envelopes:
    input:
        recording=lambda w: emg_trial()["path"],
        q_raw=f"{EMG_DIR}/kinematics/q_raw.csv",
    output:
        envelopes=f"{EMG_DIR}/envelopes.csv",
        peaks=f"{EMG_DIR}/envelopes.json",
    params:
        channels=EMG["channels"],
        envelope=EMG["envelope"],
    log:
        f"logs/{STUDY}/emg/envelopes.log",
    benchmark:
        f"benchmarks/out/{STUDY}/emg/envelopes.tsv"
    conda:
        ENV
    resources:
        mem_mb=1000,
        runtime=5,
    script:
        "../scripts/emg_envelopes.py"


rule emg_compare:
    localrule: True
    input:
        solves=emg_solves(),
        envelopes=f"{EMG_DIR}/envelopes.csv",
        peaks=f"{EMG_DIR}/envelopes.json",
        torques=expand(f"{EMG_DIR}/load_{{load}}/torques.csv", load=EMG_LOADS),
    output:
        comparison=f"{EMG_DIR}/comparison.csv",
        cocontraction=f"{EMG_DIR}/cocontraction.csv",
        summary=f"{EMG_DIR}/comparison.md",
    params:
        solved=[[c, m] for c in EMG_COSTS for m in EMG["hand_loads_kg"]],
        loads=EMG["hand_loads_kg"],
        comparison={k: EMG[k] for k in ("max_lag_s", "onoff", "cocontraction_threshold", "silent_fraction")},
        study=STUDY,
    log:
        f"logs/{STUDY}/emg/compare.log",
    benchmark:
        f"benchmarks/out/{STUDY}/emg/compare.tsv"
    conda:
        ENV
    resources:
        mem_mb=1000,
        runtime=5,
    script:
        "../scripts/emg_compare.py"


rule emg_figure:
    input:
        envelopes=f"{EMG_DIR}/envelopes.csv",
        comparison=f"{EMG_DIR}/comparison.csv",
        solves=lambda w: expand(f"{EMG_DIR}/load_{{load}}/amm-{w.cost}", load=EMG_LOADS),
    output:
        figure=report(f"{EMG_FIG}/{{cost}}_envelopes_forces.png", caption="../report/emg_envelopes_forces.rst",
                      category="EMG", subcategory="{cost}"),
    params:
        loads=EMG["hand_loads_kg"],
        onoff=EMG["onoff"],
        report=config["report"],
    wildcard_constraints:
        cost=vocab.wildcard(vocab.COSTS),
    log:
        f"logs/{STUDY}/emg/figure_{{cost}}.log",
    benchmark:
        f"benchmarks/out/{STUDY}/emg/figure_{{cost}}.tsv"
    conda:
        ENV
    resources:
        mem_mb=1000,
        runtime=5,
    script:
        "../scripts/emg_figure.py"
