"""Mamdani fuzzy inference (MATLAB Fuzzy Logic Toolbox defaults), set families, surfaces."""

from dsm_control.fuzzy.engine import FuzzyInferenceSystem, FuzzyVariable, RuleBase, centroid
from dsm_control.fuzzy.membership import MembershipFunction, gaussmf, smf, trapmf, trimf, zmf
from dsm_control.fuzzy.partition import SEVEN_TERMS, seven_set_variable, seven_triangle_output
from dsm_control.fuzzy.surface import ControlSurface, Memo

__all__ = [
    "SEVEN_TERMS",
    "ControlSurface",
    "FuzzyInferenceSystem",
    "FuzzyVariable",
    "MembershipFunction",
    "Memo",
    "RuleBase",
    "centroid",
    "gaussmf",
    "seven_set_variable",
    "seven_triangle_output",
    "smf",
    "trapmf",
    "trimf",
    "zmf",
]
