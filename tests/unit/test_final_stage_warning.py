"""The final stage says so when the finer preset finds the optimum worse than A1, and its
summary of a result keeps the separation verdict."""

from __future__ import annotations

from services.final_stage import _summary, ranking_warning
from shared.evaluation import EvaluationResult


def test_a_worse_optimum_at_the_final_preset_is_called_out() -> None:
    text = ranking_warning("rans-3d-coarse", "rans-3d", -77.8)
    assert text is not None
    assert "77.8 % worse than A1" in text and "rans-3d-coarse did not rank" in text


def test_no_warning_when_the_optimum_holds_or_nothing_is_known() -> None:
    assert ranking_warning("rans-axi-coarse", "rans-axi", 0.03) is None
    assert ranking_warning("rans-axi-coarse", "rans-axi", 0.0) is None
    assert ranking_warning("rans-axi-coarse", "rans-axi", None) is None


def test_the_summary_of_a_final_result_says_whether_its_flow_separated() -> None:
    result = EvaluationResult(status="ok", fidelity="rans-axi", speed=2.152, drag=20.0,
                              friction_drag=18.0, pressure_drag=2.0, separated=True,
                              separation_extent=0.021)
    summary = _summary(result)
    assert summary["separated"] is True and summary["separation_extent"] == 0.021
