"""The reproduction summary (exomuscle.summary): agreement, reasons, the study's own designs refitted, and the
two documents written from one table."""
from __future__ import annotations

import pandas as pd
import pytest
from exomuscle.summary import collect, document, rows, stage
from exomuscle.summary.rows import Comparison


@pytest.mark.parametrize("printed, half", [("0.75", 0.005), ("1.2e2", 5.0), ("-9.7", 0.05), ("7300", 0.5),
                                           ("6.9e1", 0.5), ("9.5e-3", 5e-5)])
def test_half_a_unit_of_the_last_printed_digit(printed, half):
    assert rows.printed_half_unit(printed) == pytest.approx(half)


def test_agreement_within_ten_percent_or_the_printed_digits():
    c = lambda study, ours: Comparison(4, "Table 4.4", "w", "aom", "iter", "", study, ours).agrees()  # noqa: E731
    assert c("100", 109.9) and not c("100", 111.0)
    assert c("0.05", 0.054)  # 8 %, and within the printed digits' half unit (0.005) as well
    assert c("2.0e-3", 2.04e-3) and not c("0.10", 0.12)
    assert c("0", 1e-17)  # a printed 0 agrees with a numerical zero
    assert c(None, 1.0) is None and c("12", None) is None


def test_a_difference_takes_the_first_matching_reason_or_says_it_has_none(tmp_path):
    path = tmp_path / "reasons.csv"
    path.write_text("# a comment\nitem,quantity,case,reason\nTable 4.1[01],*,amm-cr/*,the Cr row\n"
                    "Table 4.11,*,*,any coefficient\n")
    comparisons = [Comparison(4, "Table 4.11", "w", "amm-cr/iter", "x_pT", "", "-7.4e1", -96.0),
                   Comparison(4, "Table 4.11", "w", "amm-fo/iter", "x_pT", "", "-7.4e1", -96.0),
                   Comparison(4, "Table 4.13", "w", "aom", "p_T", "", "6300", 58.4),
                   Comparison(4, "Table 4.11", "w", "amm-fo/iter", "x_pQ", "", "-1.7e1", -16.9)]
    table = rows.frame(comparisons, rows.reasons(path))
    assert list(table["reason"]) == ["the Cr row", "any coefficient", rows.NO_REASON, ""]
    assert list(table["agrees"]) == [False, False, False, True]
    assert table.loc[0, "relative_pct"] == pytest.approx(100 * (-96 + 74) / 74)


def test_the_study_designs_refitted_reproduce_its_printed_tables_except_its_known_typos():
    """Tables 4.3, 4.10, 4.11 and Eq. 4.18-4.19 from the study's own designs: every coefficient and R² agrees with
    the printed one but the inconsistencies resources/thesis/README.md lists (RMSE_traj printed with two
    decimals, the Cr iter row, Fo's p_Mu exponent, Wen's R²_adj)."""
    table = rows.frame(collect.statistica(["aom", "amm-cr", "amm-fo", "amm-wen"]), rows.reasons())
    assert len(table) == 4 + 12 + 18 + 90
    off = table[table["agrees"] == False]  # noqa: E712
    assert set(off["case"]) == {"aom/rmse_traj_mm", "amm-cr/rmse_traj_mm", "amm-wen/rmse_traj_mm", "amm-cr/iter",
                                "amm-fo/iter", "amm-wen/iter"}
    assert not (off["case"] == "aom/iter").any()  # Eq. 4.19 and Table 4.3's iter: every printed digit
    assert set(off.loc[off["case"] == "amm-fo/iter", "quantity"]) == {"x_pMu"}
    assert set(off.loc[off["case"] == "amm-wen/iter", "quantity"]) == {"r2_adj_pct"}
    assert (off["reason"] != rows.NO_REASON).all()
    assert off.loc[off["case"] == "amm-fo/iter", "ours"].item() == pytest.approx(6.9)


@pytest.fixture
def artifacts(tmp_path):
    """Stand-ins for two stages' comparison tables, in the stages' own formats."""
    validation = tmp_path / "validation.csv"
    pd.DataFrame([{"variant": "wrapped", "reference": "mobl", "muscle": "BRA", "length_rmse_cm": 0.11,
                   "length_rrmse_pct": 0.85, "moment_arm_rmse_cm": 0.13, "moment_arm_rrmse_pct": 6.1,
                   "study_length_rmse_cm": 0.1, "study_length_rrmse_pct": 0.8, "study_moment_arm_rmse_cm": 0.3,
                   "study_moment_arm_rrmse_pct": 14.5},
                  {"variant": "printed", "reference": "mobl", "muscle": "BRA", "length_rmse_cm": 9.0,
                   "length_rrmse_pct": 9.0, "moment_arm_rmse_cm": 9.0, "moment_arm_rrmse_pct": 9.0,
                   "study_length_rmse_cm": 0.1, "study_length_rrmse_pct": 0.8, "study_moment_arm_rmse_cm": 0.3,
                   "study_moment_arm_rrmse_pct": 14.5}]).to_csv(validation, index=False)
    ocp = tmp_path / "study_weights_vs_thesis.csv"
    pd.DataFrame([{"variant": "aom", "status": "Solve_Succeeded", "success": True, "rmse_traj_mm": 0.74,
                   "thesis_rmse_traj_mm": 0.75, "iter": 4, "thesis_iter": 100, "rrmse_q_pct": None,
                   "thesis_rrmse_q_pct": None, "wall_s": 0.6, "thesis_table": 4.4}]).to_csv(ocp, index=False)
    figure = tmp_path / "figures" / "lengths.png"
    figure.parent.mkdir()
    figure.write_bytes(b"png")
    caption = tmp_path / "lengths.rst"
    caption.write_text("Musculotendon ``length`` of each muscle,\n**ours** against {Holzbaur}.\n")
    return {"muscles": str(validation), "study_weights": str(ocp)}, str(figure), str(caption)


def test_summary_documents_from_one_table(tmp_path, artifacts):
    sources, figure, caption = artifacts
    out = tmp_path / "report"
    table = stage.write_summary("tiny", sources, "wrapped", ["cr"],
                                [{"chapter": 3, "path": figure, "study_counterpart": "Figure 3.5", "caption": caption}],
                                str(out / "summary.csv"), str(out / "summary.md"), str(out / "landing.rst"))
    # only the configured variant's muscles; Table 4.4's two numbers; the refit of aom and amm-cr
    assert set(table.loc[table["chapter"] == 3, "case"]) == {"wrapped/mobl/BRA"}
    assert table.loc[(table["item"] == "Table 4.4") & (table["quantity"] == "rmse_traj_mm"), "agrees"].item()
    assert not table.loc[(table["item"] == "Table 4.4") & (table["quantity"] == "iter"), "agrees"].item()
    assert list(table["chapter"]) == sorted(table["chapter"])
    assert pd.read_csv(out / "summary.csv").shape == table.shape
    md = (out / "summary.md").read_text()
    assert "| 3 | Table 3.3 | elbow moment arm against Holzbaur's model | 2 | 0 |" in md
    assert "![lengths.png](../figures/lengths.png)" in md  # relative to summary.md
    assert "Musculotendon length of each muscle, ours against {Holzbaur}." in md
    rst = (out / "landing.rst").read_text()
    assert "{" not in rst and "}" not in rst  # Snakemake renders the landing page with Jinja2
    assert "`lengths.png`_ (the study's Figure 3.5)" in rst


def test_the_landing_page_is_valid_restructuredtext(tmp_path, artifacts):
    docutils = pytest.importorskip("docutils.core")
    sources, figure, caption = artifacts
    out = tmp_path / "r"
    stage.write_summary("tiny", sources, "wrapped", ["cr"],
                        [{"chapter": 3, "path": figure, "study_counterpart": "", "caption": caption}],
                        str(out / "s.csv"), str(out / "s.md"), str(out / "landing.rst"))
    text = (out / "landing.rst").read_text() + "\n.. _lengths.png: javascript:void(0)\n"
    html = docutils.publish_parts(text, writer="html", settings_overrides={"halt_level": 2,
                                                                                "report_level": 5})["html_body"]
    assert "<table" in html and "Reproduction summary: study tiny" in html


def test_a_missing_figure_is_named(tmp_path, artifacts):
    sources, _, caption = artifacts
    with pytest.raises(FileNotFoundError, match="nowhere.png"):
        stage.write_summary("tiny", sources, "wrapped", [], [{"chapter": 3, "path": str(tmp_path / "nowhere.png"),
                                                             "caption": caption}],
                            str(tmp_path / "a.csv"), str(tmp_path / "a.md"), str(tmp_path / "a.rst"))


def test_overview_counts(artifacts):
    sources, _, _ = artifacts
    table = rows.frame(stage.comparisons(sources, "wrapped", []), rows.reasons())
    ov = document.overview(table).set_index(["item", "what"])
    assert ov.loc[("Table 3.2", "musculotendon length against Holzbaur's model"), "agree"] == 2
    assert ov.loc[("Table 4.4", "OCP solved at the study's optimal weights"), ["numbers", "agree"]].tolist() == [2, 1]


def test_the_moco_verdict_names_each_muscle_beyond_the_criterion():
    """Two muscles at 0.5 and 2.3 % of F_max: one beyond 2 %, named with its figure; the shoulder's residual
    shares of both solvers beside each other, the elbow's reserve left to the table."""
    from exomuscle.summary.document import moco_lines

    def row(section, item, quantity, ours="", moco="", value=""):
        return {"section": section, "item": item, "quantity": quantity, "unit": "", "ours": ours, "moco": moco,
                "value": value}

    table = pd.DataFrame([row("muscle", "BIClong", "rms_difference_over_fmax", value=2.3),
                          row("muscle", "BRA", "rms_difference_over_fmax", value=0.5),
                          row("elbow_flexion", "residual", "share_at_peak", 0.2, 0.1),
                          row("shoulder_flexion", "residual", "share_at_peak", 79.4, 81.0)])
    line = moco_lines(table)[0]
    assert "1 of 2 muscles beyond 2 % of F_max" in line and "BIClong 2.30 %" in line and "BRA" not in line
    assert "shoulder_flexion: residual at the peak 79 % ours, 81 % Moco's" in line and "elbow_flexion" not in line
    table.loc[0, "value"] = 1.9
    assert "every muscle within 2 % of F_max (RMS) of Moco's, the largest BIClong 1.90 %" in moco_lines(table)[0]
    assert moco_lines(None) == []


def test_table_5_1_takes_the_last_trial_of_the_sizing_by_selection(tmp_path):
    """Three trials, S2 the motors' selection (a sizing.csv of exomuscle.exo.sizing.stage): its success and its
    smallest user-joint reduction beside the study's S2 (succeeded, every joint lowered by at least 97.8 %); with no
    selection trial, the last trial run."""
    path = tmp_path / "sizing.csv"
    pd.DataFrame({"trial": ["control", "s2", "a7"], "select": ["", "motors", ""], "success": [False, True, False],
                  "min_reduction_pct": [0.0, 98.5, -20.0]}).to_csv(path, index=False)
    success, reduction = collect.exo_sizing(str(path))
    assert (success.item, success.case, success.quantity, success.ours) == ("Table 5.1", "s2", "success", 1.0)
    assert success.agrees()
    assert (reduction.study_value, reduction.ours) == (97.8, 98.5) and reduction.agrees()
    pd.DataFrame({"trial": ["control", "a7"], "select": ["", ""], "success": [False, False],
                  "min_reduction_pct": [0.0, -20.0]}).to_csv(path, index=False)
    success, reduction = collect.exo_sizing(str(path))
    assert (success.case, success.ours, success.agrees()) == ("a7", 0.0, False)
    assert reduction.agrees() is False


def test_the_misalignment_rows_put_c_at_the_largest_offset_beside_the_studys_c(tmp_path):
    """Two lines of a sweep (misalignment_vs_thesis.csv): each row's C at its largest offset beside Table 5.3's C of
    its task and cost; a task the study did not tabulate gives no row."""
    path = tmp_path / "misalignment_vs_thesis.csv"
    pd.DataFrame({"braces": ["rigid", "rigid", "rigid"], "axis": ["elbow", "shoulder", "elbow"],
                  "line": ["translation", "rotation", "translation"], "unit": ["mm", "deg", "mm"],
                  "task": ["es", "zc", "efe"], "cost": ["cr", "cr", "cr"], "largest_offset": [20.0, 10.0, 20.0],
                  "c_at_largest_pct": [7.5, 3.0, 1.0], "thesis_c_pct": [7.0, 14.1, float("nan")]}).to_csv(path,
                                                                                                     index=False)
    es, zc = collect.exo_misalignment(str(path))
    assert (es.case, es.study_value, es.ours, es.agrees()) == ("rigid/elbow/translation/es/cr", 7.0, 7.5, True)
    assert "20 mm" in es.what and (zc.case, zc.agrees()) == ("rigid/shoulder/rotation/zc/cr", False)
