import pytest

from insertbench.checks.seams import probe
from insertbench.tasks import metal_part, plug


@pytest.mark.parametrize("clearance_mm", [0.28, 0.01])
def test_coincident_contacts_stop_an_impact_as_one_contact_does(clearance_mm):
    spec = metal_part(clearance_mm)
    edge = probe(spec, "edge", speed_m_s=0.1, force_n=10.0)
    single = probe(spec, "edge_wall_only", speed_m_s=0.1, force_n=10.0)
    # the wall-chamfer edge is found once by each box: the chamfer's points double the wall's
    assert edge.contacts == 2 * single.contacts
    for run in (edge, single):  # both came to rest pressed with the applied force
        assert run.normal_force_n == pytest.approx(10.0, rel=1e-3)
    assert edge.max_depth_m == pytest.approx(single.max_depth_m, rel=1e-3)
    # the static residual is the regularisation's: it falls as 1/N
    assert edge.static_depth_m == pytest.approx(single.static_depth_m / 2, rel=1e-2)
    assert edge.static_depth_m < 1e-3 * edge.max_depth_m


def test_probe_refuses_what_it_cannot_measure():
    with pytest.raises(ValueError, match="box bore"):
        probe(plug(), "edge", 0.1, 10.0)
    with pytest.raises(ValueError, match="place"):
        probe(metal_part(0.08), "corner", 0.1, 10.0)
    with pytest.raises(ValueError, match="force"):
        probe(metal_part(0.08), "edge", 0.1, 0.0)
