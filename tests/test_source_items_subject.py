"""The isolation and joint-tuning report items compute on the report's own vehicle when it has
what they study (a unit with its own force; several units), else on the shipped three-unit
car, whose name the item then states."""
from pathlib import Path
from types import SimpleNamespace

from rail_mbs import Vehicle
from rail_mbs.report.items.sources import isolation_subject, joint_subject


def test_the_paper_car_falls_back_to_the_shipped_three_unit_car():
    ctx = SimpleNamespace(model="crh-trailer")
    assert isolation_subject(ctx) == ("crh-trailer-3-equipment", "converter_front")
    assert joint_subject(ctx) == ("crh-trailer-3-equipment", ("converter_front", "converter_rear"))


def test_a_vehicle_with_its_own_units_is_used(tmp_path):
    ctx = SimpleNamespace(model="crh-trailer-flexible-3-equipment")
    vehicle = Vehicle.load(ctx.model)
    excited = [u.name for u in vehicle.equipment if u.excitation_amplitude > 0]
    assert isolation_subject(ctx) == (ctx.model, excited[0])
    model, units = joint_subject(ctx)
    assert model == ctx.model and vehicle.absorber.name not in units
    assert set(units) | {vehicle.absorber.name} == {u.name for u in vehicle.equipment}


def test_units_without_a_source_leave_isolation_on_the_shipped_car(tmp_path):
    source = Path(Vehicle.load("crh-trailer-3-equipment").path).read_text(encoding="utf-8")
    lines = [ln for ln in source.splitlines() if not ln.startswith("excitation_")]
    path = tmp_path / "quiet-3.toml"
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")
    ctx = SimpleNamespace(model=str(path))
    assert not any(u.excitation_amplitude for u in Vehicle.load(path).equipment)
    assert isolation_subject(ctx) == ("crh-trailer-3-equipment", "converter_front")
    assert joint_subject(ctx)[0] == str(path)
