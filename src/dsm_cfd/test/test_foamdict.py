"""The OpenFOAM dictionary formatter."""

import math

import pytest

from dsm_cfd.foamdict import Named, Quoted, foam_file, inline, number, uniform


def test_numbers_are_short_and_exact():
    assert number(1) == '1'
    assert number(2.0) == '2'
    assert number(0.1) == '0.1'
    assert number(1.6e-6) == '1.6e-06'
    assert number(1e15) == '1e+15'
    assert float(number(6.510000000000001)) == 6.510000000000001
    with pytest.raises(ValueError):
        number(math.nan)
    with pytest.raises(TypeError):
        number(True)


def test_inline_values():
    assert inline((1.0, 0, -2.5)) == '(1 0 -2.5)'
    assert inline(((1e15, 2),)) == '((1e+15 2))'
    assert inline(True) == 'true' and inline(False) == 'false'
    assert inline(Quoted('body.eMesh')) == '"body.eMesh"'
    assert inline('Gauss linear') == 'Gauss linear'
    assert uniform((0.5, 0, 0)) == 'uniform (0.5 0 0)'
    assert uniform(0) == 'uniform 0'


def test_nested_dictionaries_lists_and_named_items():
    text = foam_file('example', {
        'application': 'simpleFoam',
        'sub': {'deep': {'level': (1, 2)}, Quoted('(k|omega)'): 0.7},
        'vertices': [(0, 0, 0), (1, 0, 0)],
        'boundary': [Named('inlet', {'type': 'patch', 'faces': [(0, 4, 7, 3)]})],
        'features': [{'file': Quoted('body.eMesh'), 'level': 2}],
        '#include': Quoted('meshQualityDict'),
        'empty': [],
    }, location='system')
    expected = '''/* written by dsm_cfd (dsm cfd) */
FoamFile
{
    version         2;
    format          ascii;
    class           dictionary;
    location        "system";
    object          example;
}

application     simpleFoam;
sub
{
    deep
    {
        level           (1 2);
    }
    "(k|omega)"     0.7;
}
vertices
(
    (0 0 0)
    (1 0 0)
);
boundary
(
    inlet
    {
        type            patch;
        faces
        (
            (0 4 7 3)
        );
    }
);
features
(
    {
        file            "body.eMesh";
        level           2;
    }
);
#include "meshQualityDict"
empty
(
);
'''
    assert text == expected


def test_a_quoted_string_cannot_hold_a_quote():
    with pytest.raises(ValueError):
        str(Quoted('a"b'))
