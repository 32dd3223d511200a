"""Parameter dataclasses: every field is validated on construction, naming the field."""

import math
from dataclasses import fields

import numpy as np
import pytest

from rigidring.params import (SYMBOLS, InPlaneParams, OperatingCondition, OutOfPlaneParams,
                              ParameterError, TireParams)

IN_PLANE = dict(m_a=30.0, m_b=37.2, I_ay=1.2, I_by=5.586, k_bx=1.18e7, c_bx=1589.2,
                k_bz=1.18e7, c_bz=1589.2, k_btheta=7.58e5, c_btheta=17.0, k_vr=4.378e5,
                c_vr=542.4, k_cx=9.19e4, k_k=2.43e4, R=0.42, R_e=0.329, a=0.2645,
                k_soil=6.6e4, c_soil=0.0, mu_x=0.8, rrc=0.238)
OUT_OF_PLANE = dict(m_a=30.0, m_b=37.2, I_ax=0.74, I_bx=5.586, k_by=1.25e6, c_by=1437.0,
                    k_bgamma=2.06557e5, c_bgamma=148.0, k_l=2.87913e5, c_l=962.0,
                    k_f=2.7043e4, k_M=733.0, sigma=0.064, R=0.42, k_l_soil=9.14686e5,
                    c_l_soil=1098.0, mu_y=0.8)


def _cases(cls, base):
    """(cls, base, field, bad value, expected message) for every field and every bad kind."""
    out = []
    for f in fields(cls):
        for bad, why in ((float("nan"), "finite"), (float("inf"), "finite"),
                         (-1.0, ">"), ("1.0", "real number"), (True, "real number"),
                         ([1.0], "real number")):
            out.append(pytest.param(cls, base, f.name, bad, why, id=f"{cls.__name__}.{f.name}-"
                                    f"{bad!r}"))
    return out


@pytest.mark.parametrize("cls,base,name,bad,why",
                         _cases(InPlaneParams, IN_PLANE) + _cases(OutOfPlaneParams,
                                                                  OUT_OF_PLANE))
def test_every_field_rejects_nan_inf_negative_wrong_type(cls, base, name, bad, why):
    with pytest.raises(ParameterError) as err:
        cls(**{**base, name: bad})
    msg = str(err.value)
    assert msg.startswith(f"{name}:") and why in msg


@pytest.mark.parametrize("cls,base", [(InPlaneParams, IN_PLANE),
                                      (OutOfPlaneParams, OUT_OF_PLANE)])
def test_zero_allowed_only_for_dampers_and_coefficients(cls, base):
    """A damper (or rolling resistance) may be zero; a mass, stiffness or length may not."""
    for f in fields(cls):
        if f.name in cls._ZERO_OK:
            cls(**{**base, f.name: 0.0})
        else:
            with pytest.raises(ParameterError, match=f"^{f.name}: must be > 0"):
                cls(**{**base, f.name: 0.0})


def test_valid_sets_construct_and_numpy_scalars_become_floats():
    ip = InPlaneParams(**{**IN_PLANE, "k_bz": np.float32(1.18e7), "m_a": np.int64(30)})
    assert type(ip.k_bz) is float and type(ip.m_a) is float and ip.m_a == 30.0
    op = OutOfPlaneParams(**OUT_OF_PLANE)
    p = TireParams(ip, op, OperatingCondition(6000.0, 193e3))
    assert p.condition.load == 6000.0


def test_series_relations():
    """k_tot = 1/(1/k_bz + 1/(1/(1/k_vr + 1/k_soil))); on rigid ground k_contact = k_vr;
    k_cy from 1/k_l = 1/k_by + R^2/k_bgamma + 1/k_cy."""
    ip = InPlaneParams(**IN_PLANE)
    kc = 1 / (1 / IN_PLANE["k_vr"] + 1 / IN_PLANE["k_soil"])
    assert ip.k_contact == pytest.approx(kc, rel=1e-14)
    assert ip.k_tot == pytest.approx(1 / (1 / IN_PLANE["k_bz"] + 1 / kc), rel=1e-14)
    assert InPlaneParams(**{**IN_PLANE, "k_soil": None}).k_contact == IN_PLANE["k_vr"]
    op = OutOfPlaneParams(**OUT_OF_PLANE)
    inv = 1 / op.k_l - 1 / op.k_by - op.R**2 / op.k_bgamma
    assert op.k_cy == pytest.approx(1 / inv, rel=1e-12)
    assert op.k_l_tot_soil == pytest.approx(1 / (1 / op.k_l + 1 / op.k_l_soil), rel=1e-14)


def test_infeasible_relations_are_refused():
    with pytest.raises(ParameterError, match="^k_l:"):
        OutOfPlaneParams(**{**OUT_OF_PLANE, "k_l": 1e7})
    with pytest.raises(ParameterError, match="^R_e:"):
        InPlaneParams(**{**IN_PLANE, "R_e": 0.5})
    with pytest.raises(ParameterError, match="^a:"):
        InPlaneParams(**{**IN_PLANE, "a": 0.5})
    with pytest.raises(ParameterError, match="^m_b:"):
        TireParams(InPlaneParams(**IN_PLANE), OutOfPlaneParams(**{**OUT_OF_PLANE, "m_b": 40.0}))


@pytest.mark.parametrize("field,bad", [("load", -1.0), ("pressure", float("nan")),
                                       ("speed", float("inf")), ("load", "6000")])
def test_operating_condition_validates(field, bad):
    kw = dict(load=6000.0, pressure=193e3, speed=1.0)
    kw[field] = bad
    with pytest.raises(ParameterError, match=f"^{field}:"):
        OperatingCondition(**kw)


def test_replace_revalidates_and_symbols_cover_fields():
    ip = InPlaneParams(**IN_PLANE)
    assert ip.replace(k_bz=2e7).k_bz == 2e7
    with pytest.raises(ParameterError, match="^k_bz:"):
        ip.replace(k_bz=-1.0)
    for cls in (InPlaneParams, OutOfPlaneParams):
        for f in fields(cls):
            assert f.name in SYMBOLS, f.name
    assert math.isclose(ip.as_dict()["k_bz"], 1.18e7)
