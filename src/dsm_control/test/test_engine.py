"""Mamdani engine against scikit-fuzzy as an independent implementation."""

import numpy as np
import pytest
import skfuzzy
from skfuzzy import control as skctrl

from dsm_control.fuzzy import (
    SEVEN_TERMS,
    ControlSurface,
    FuzzyInferenceSystem,
    RuleBase,
    seven_set_variable,
    seven_triangle_output,
)
from dsm_control.ratio import DELTA_KD_TABLE, DELTA_KI_TABLE, DELTA_KP_TABLE
from dsm_control.speed import TABLE_2
from dsm_control.validation import ParameterError


def skfuzzy_degree(mf, x):
    """Degree of crisp x in one of our sets, computed by scikit-fuzzy's own functions."""
    xs = np.array([x])
    p = list(mf.params)
    if mf.kind == "trimf":
        return float(skfuzzy.trimf(xs, p)[0])
    if mf.kind == "trapmf":
        return float(skfuzzy.trapmf(xs, p)[0])
    if mf.kind == "gaussmf":
        return float(skfuzzy.gaussmf(xs, p[1], p[0])[0])
    if mf.kind == "zmf":
        return float(skfuzzy.zmf(xs, *p)[0])
    return float(skfuzzy.smf(xs, *p)[0])


def skfuzzy_sampled(mf, y):
    p = list(mf.params)
    if mf.kind == "trimf":
        return skfuzzy.trimf(y, p)
    if mf.kind == "trapmf":
        return skfuzzy.trapmf(y, p)
    if mf.kind == "gaussmf":
        return skfuzzy.gaussmf(y, p[1], p[0])
    return skfuzzy.zmf(y, *p) if mf.kind == "zmf" else skfuzzy.smf(y, *p)


def matlab_centroid_via_skfuzzy(y, mu):
    """MATLAB's discrete centroid sum(mu y)/sum(mu) is the exact centroid of the step
    function that holds mu_j on [y_j - h/2, y_j + h/2]; scikit-fuzzy integrates that
    step function exactly (zero-width jumps contribute nothing)."""
    h = y[1] - y[0]
    edges = y[0] - 0.5 * h + h * np.arange(len(y) + 1)
    xs = np.column_stack([edges[:-1], edges[1:]]).ravel()
    return skfuzzy.defuzz(xs, np.repeat(mu, 2), "centroid")


def oracle(inputs, outputs, tables, n_points, x):
    """Mamdani min/min/max with scikit-fuzzy membership functions and defuzzifier."""
    e_var, a_var = inputs
    xe = float(np.clip(x[0], e_var.low, e_var.high))
    xa = float(np.clip(x[1], a_var.low, a_var.high))
    mu_e = [skfuzzy_degree(mf, xe) for _, mf in e_var.terms]
    mu_a = [skfuzzy_degree(mf, xa) for _, mf in a_var.terms]
    crisp, sets = [], []
    for out, table in zip(outputs, tables, strict=True):
        y = np.linspace(out.low, out.high, n_points)
        sampled = {name: skfuzzy_sampled(mf, y) for name, mf in out.terms}
        aggregated = np.zeros_like(y)
        for i, row in enumerate(table):
            for j, consequent in enumerate(row):
                w = min(mu_e[i], mu_a[j])
                aggregated = np.fmax(aggregated, np.fmin(w, sampled[consequent]))
        crisp.append(matlab_centroid_via_skfuzzy(y, aggregated))
        sets.append(aggregated)
    return np.array(crisp), sets


def random_inputs(rng, e_range, a_range, n):
    """Uniform over 1.3x the universes (so ~23 % fall outside), plus the exact set peaks."""
    pts = np.column_stack([rng.uniform(-1.3, 1.3, n) * e_range,
                           rng.uniform(-1.3, 1.3, n) * a_range])
    peaks = np.array([(e, a) for e in np.linspace(-e_range, e_range, 7)
                      for a in np.linspace(-a_range, a_range, 7)])
    return np.vstack([pts, peaks])


CASES = [
    ("trapmf", "trimf", 101), ("zmf", "trimf", 101), ("zmf", "gaussmf", 101),
    ("trapmf", "gaussmf", 51),
]


@pytest.mark.parametrize("end, inner, n_points", CASES)
def test_speed_table_system_equals_skfuzzy_oracle(end, inner, n_points):
    e = seven_set_variable("e", -1.0, 1.0, end, inner)
    a = seven_set_variable("alpha", -0.5, 0.5, end, inner)
    v = seven_triangle_output("V", 0.2, 0.5)
    fis = FuzzyInferenceSystem([e, a], [v], RuleBase.from_table(e, a, [v], [TABLE_2]), n_points)
    x = random_inputs(np.random.default_rng(7), 1.0, 0.5, 1500)
    ours = fis.evaluate(x)
    results = [oracle((e, a), (v,), (TABLE_2,), n_points, p) for p in x]
    theirs = np.array([crisp for crisp, _ in results])
    np.testing.assert_allclose(ours, theirs, rtol=1e-6, atol=1e-12)
    # the aggregated output sets themselves, not only their centroids
    np.testing.assert_allclose(fis.aggregate(x)[0], np.array([s[0] for _, s in results]),
                               atol=1e-12)
    assert np.mean(np.abs(x[:, 0]) > 1.0) > 0.15  # out-of-universe inputs were exercised


def test_three_output_gain_system_equals_skfuzzy_oracle():
    e = seven_set_variable("error", -1.0, 1.0, "zmf", "trimf")
    a = seven_set_variable("rate", -0.5, 0.5, "zmf", "trimf")
    outs = [seven_set_variable(n, -r, r, "zmf", "trimf")
            for n, r in (("dKp", 0.3), ("dKi", 0.06), ("dKd", 3.0))]
    tables = (DELTA_KP_TABLE, DELTA_KI_TABLE, DELTA_KD_TABLE)
    fis = FuzzyInferenceSystem([e, a], outs, RuleBase.from_table(e, a, outs, tables), 101)
    x = random_inputs(np.random.default_rng(11), 1.0, 0.5, 1000)
    ours = fis.evaluate(x)
    theirs = np.array([oracle((e, a), outs, tables, 101, p)[0] for p in x])
    scale = np.array([0.3, 0.06, 3.0])
    np.testing.assert_allclose(ours / scale, theirs / scale, rtol=1e-6, atol=1e-9)
    # a single point (aggregated in one broadcast) gives what the batch (set by set) gives
    batch = fis.aggregate(x[:100])
    for k, p in enumerate(x[:100]):
        for one, many in zip(fis.aggregate(p), batch, strict=True):
            assert np.array_equal(one[0], many[k])


@pytest.mark.filterwarnings("ignore::DeprecationWarning")
def test_rule_semantics_agree_with_skfuzzy_control_system():
    """scikit-fuzzy's own rule machinery, with its continuous centroid: our discrete centroid
    converges to it as the output universe is refined (first-order in the spacing)."""
    e = seven_set_variable("e", -1.0, 1.0, "trapmf", "trimf")
    a = seven_set_variable("alpha", -0.5, 0.5, "trapmf", "trimf")
    v = seven_triangle_output("V", 0.2, 0.5)
    fis = FuzzyInferenceSystem([e, a], [v], RuleBase.from_table(e, a, [v], [TABLE_2]), 3001)
    ant_e = skctrl.Antecedent(np.linspace(-1.0, 1.0, 601), "e")
    ant_a = skctrl.Antecedent(np.linspace(-0.5, 0.5, 601), "alpha")
    con = skctrl.Consequent(np.linspace(v.low, v.high, 601), "V")
    for var, sk in ((e, ant_e), (a, ant_a), (v, con)):
        for name, mf in var.terms:
            sk[name] = skfuzzy_sampled(mf, sk.universe)
    rules = [skctrl.Rule(ant_e[SEVEN_TERMS[i]] & ant_a[SEVEN_TERMS[j]], con[TABLE_2[i][j]])
             for i in range(7) for j in range(7)]
    sim = skctrl.ControlSystemSimulation(skctrl.ControlSystem(rules))
    x = random_inputs(np.random.default_rng(3), 1.0, 0.5, 50)
    for point, ours in zip(x, fis.evaluate(x)[:, 0], strict=True):
        sim.input["e"], sim.input["alpha"] = point
        sim.compute()
        assert ours == pytest.approx(sim.output["V"], abs=2e-4)


@pytest.mark.parametrize("end, inner", [("trapmf", "trimf"), ("zmf", "gaussmf")])
def test_surface_matches_full_inference(end, inner):
    e = seven_set_variable("e", -1.0, 1.0, end, inner)
    a = seven_set_variable("alpha", -0.5, 0.5, end, inner)
    v = seven_triangle_output("V", 0.2, 0.5)
    fis = FuzzyInferenceSystem([e, a], [v], RuleBase.from_table(e, a, [v], [TABLE_2]))
    surface = ControlSurface(fis, 361)
    x = random_inputs(np.random.default_rng(5), 1.0, 0.5, 5000)
    full = fis.evaluate(x)
    np.testing.assert_allclose(surface.evaluate_batch(x), full, atol=1e-3)
    for point, expected in zip(x[:200], full[:200], strict=True):
        assert surface.evaluate(*point)[0] == pytest.approx(expected[0], abs=1e-3)


def test_no_firing_rule_gives_universe_middle():
    lonely = seven_set_variable("x", -1.0, 1.0)
    out = seven_triangle_output("y", 0.0, 6.0)
    rules = RuleBase(np.array([[0]]), np.array([[6]]))  # only "x is NB -> y is PB"
    fis = FuzzyInferenceSystem([lonely], [out], rules)
    assert fis.evaluate([1.0])[0] == pytest.approx(0.5 * (out.low + out.high))
    assert fis.evaluate([-1.0])[0] == pytest.approx(6.0, abs=1e-9)


def test_bad_inputs_and_tables_are_named():
    e = seven_set_variable("e", -1.0, 1.0)
    a = seven_set_variable("alpha", -0.5, 0.5)
    v = seven_triangle_output("V", 0.2, 0.5)
    fis = FuzzyInferenceSystem([e, a], [v], RuleBase.from_table(e, a, [v], [TABLE_2]))
    with pytest.raises(ParameterError, match="2 columns"):
        fis.evaluate([0.1, 0.2, 0.3])
    with pytest.raises(ParameterError, match="finite"):
        fis.evaluate([np.nan, 0.0])
    bad = [list(row) for row in TABLE_2]
    bad[2][3] = "XX"
    with pytest.raises(ParameterError, match="'V' has no fuzzy set 'XX'"):
        RuleBase.from_table(e, a, [v], [bad])
    with pytest.raises(ParameterError, match="7 x 7"):
        RuleBase.from_table(e, a, [v], [TABLE_2[:6]])
