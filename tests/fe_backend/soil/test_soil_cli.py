"""``rigidring soil card``: conversion printed as JSON; inadmissible cards give exit code 2."""

import json
import math

from rigidring.cli import main


def test_soil_card_json_lete_sand(capsys):
    """LETE sand: K = C1 = 17 MPa, G = 7 MPa, k_c = sigma_y / sqrt(3) = 51.96 kPa."""
    assert main(["soil", "card", "--soil", "lete_sand", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["bulk_modulus_Pa"] == 17e6 and out["shear_modulus_Pa"] == 7e6
    assert math.isclose(out["k_c_Pa"], 0.09e6 / math.sqrt(3), rel_tol=1e-12)


def test_soil_card_refuses_negative_poisson_with_exit_2(capsys):
    assert main(["soil", "card", "--soil", "clayey_loam"]) == 2
    assert "Poisson's ratio -0.2241 < 0" in capsys.readouterr().err
    assert main(["soil", "card", "--soil", "clayey_loam", "--negative-poisson", "keep_bulk",
                 "--json"]) == 0
    assert math.isclose(json.loads(capsys.readouterr().out)["poisson_ratio_1"], 0.3)


def test_soil_card_direct_needs_all_values(capsys):
    assert main(["soil", "card", "--soil", "direct", "--density", "1500"]) == 2
    assert "--bulk-modulus-MPa" in capsys.readouterr().err
