"""softdyn.Scene: the scenes of the CLI, keys read and set by name, and bad input refused
with the key in the message, as the CLI refuses it."""

from __future__ import annotations

import pytest

import softdyn
from softdyn import Scene, SceneError


def test_demo_and_default_are_the_cli_scenes(cli):
    assert Scene.demo() == Scene.from_toml_str(cli("scene", "--demo").stdout)
    assert Scene.default() == Scene.from_toml_str(cli("scene", "--default").stdout)
    assert Scene() == Scene.default()


def test_a_scene_file_round_trips_bit_for_bit(tmp_path):
    s = Scene.demo().replace(h0=1.2345678901234567e-3, n=77, seed=12345)
    path = tmp_path / "s.toml"
    text = s.to_toml(path)
    assert Scene.from_toml(path) == s
    assert Scene.from_toml_str(text) == s
    assert path.read_text() == text


def test_keys_are_read_by_name_path_and_table():
    s = Scene.demo()
    assert s.h0 == s["h0"] == s["material.h0"] == s.material["h0"] == 5e-2
    assert s.n == 150 and s.preset == "fast" and s.kind == "creep"
    assert s["material.size_distribution.kind"] == "uniform"
    assert s.shear_rate is None  # a key of another protocol, unset
    assert "material.h0" in s.keys() and "protocol.tau" in s.keys()
    assert s.to_dict()["protocol"]["tau"] == s.tau
    assert s.dt == s.dt_over_tm * s.kappa / (3 * 3.141592653589793)
    assert "h0" in dir(s)
    with pytest.raises(AttributeError, match="h00"):
        _ = s.h00


def test_replace_returns_a_new_validated_scene():
    s = Scene.demo()
    t = s.replace(h0=2e-3, n=500, **{"protocol.tau": 0.3})
    assert (t.h0, t.n, t.tau) == (2e-3, 500, 0.3)
    assert s.h0 == 5e-2, "the scene itself is unchanged"
    assert t.replace(h0=5e-2, n=150, tau=0.5) == s
    bidisperse = s.replace(size_distribution={"kind": "bidisperse", "ratio": 1.4})
    assert bidisperse["material.size_distribution.ratio"] == 1.4


def test_replace_follows_the_command_lines_rules_for_presets_and_protocols():
    s = Scene.demo()
    assert s.replace(dt_over_tm=20).preset == "custom"
    assert s.replace(dt_over_tm=40).preset == "fast"
    f = s.replace(preset="faithful")
    assert (f.particle_scheme, f.dt_over_tm) == ("gear", 0.2)
    rate = s.replace(shear_rate=0.1)
    assert rate.kind == "rate" and rate.shear_rate == 0.1


@pytest.mark.parametrize(
    "keys, key, words",
    [
        ({"h0": -1.0}, "material.h0", "must be positive"),
        ({"h0": float("nan")}, "material.h0", "finite"),
        ({"n": 1.5}, "system.n", "not valid"),
        ({"preset": "quick"}, "numerics.preset", "not valid"),
        ({"order": 3}, "numerics.order", "1 \\(backward Euler\\) or 2"),
        ({"order": 2}, "numerics.order", "needs numerics.particle_scheme"),
        ({"h00": 1.0}, "h00", "not a known scene key"),
        ({"material.h00": 1.0}, "material.h00", "not a known key"),
    ],
)
def test_a_bad_key_or_value_raises_scene_error_naming_the_key(keys, key, words):
    with pytest.raises(SceneError, match=words) as e:
        Scene.demo().replace(**keys)
    assert e.value.key == key
    assert key in str(e.value)
    assert isinstance(e.value, ValueError)


def test_a_bad_scene_file_raises_the_cli_error(cli, tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text("[material]\nh0 = -1\n")
    p = cli("scene", "--check", bad, check=False)
    assert p.returncode != 0
    with pytest.raises(SceneError) as e:
        Scene.from_toml(bad)
    assert p.stderr.strip() == f"error: {e.value}"
    assert e.value.key == "material.h0"
    unknown = tmp_path / "unknown.toml"
    unknown.write_text("[protocol]\ntau = 0.5\nomegaa = 1\n")
    with pytest.raises(SceneError, match="protocol.omegaa") as e:
        Scene.from_toml(unknown)
    assert e.value.key == "protocol.omegaa"


def test_shear_refuses_unknown_and_packing_keys_before_writing(pair, tmp_path):
    packing = pair["packing"]
    with pytest.raises(SceneError, match="omegaa") as e:
        softdyn.shear(packing, tmp_path / "a", omegaa=1.0)
    assert e.value.key == "omegaa"
    with pytest.raises(SceneError, match="belong to the packing") as e:
        softdyn.shear(packing, tmp_path / "b", h0=1e-2)
    assert e.value.key == "material.h0"
    with pytest.raises(SceneError, match="protocol.tau") as e:
        softdyn.shear(packing, tmp_path / "c", tau=float("inf"))
    with pytest.raises(ValueError, match="vtk_every"):
        softdyn.shear(packing, tmp_path / "d", vtk_every=-1.0)
    assert not any((tmp_path / x).exists() for x in "abcd")
