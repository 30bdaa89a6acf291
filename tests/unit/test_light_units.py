"""A model file's lights in tessera's units: glTF's KHR_lights_punctual gives lux and candela
(an irradiance), tessera's intensity is what a white Lambertian facing the light shows
(passes/pbr.py), so a glTF light's intensity is divided by pi; FBX intensities stay as stated."""

import math

import pytest

from model_files import quad_writer
from tessera.assets.model_scene import gltf_light_units, open_scene


@pytest.mark.parametrize("kind, extra", [("directional", {}), ("point", {"range": 5.0}),
                                         ("spot", {"spot": {"outerConeAngle": 0.6}})])
def test_a_gltf_light_of_pi_is_tessera_intensity_one(tmp_path, kind, extra):
    writer = quad_writer()
    writer.doc["extensionsUsed"] = ["KHR_lights_punctual"]
    writer.doc["extensions"] = {"KHR_lights_punctual": {"lights": [{"type": kind, "intensity": math.pi, **extra}]}}
    writer.node(translation=[0.5, 2.0, 1.0], extensions={"KHR_lights_punctual": {"light": 0}})
    scene = open_scene(writer.write_gltf(tmp_path / "lit.gltf"))
    light = {"directional": scene.sun, "point": (scene.point_lights or [None])[0],
             "spot": (scene.spot_lights or [None])[0]}[kind]
    assert light is not None and light.intensity == pytest.approx(1.0)


def test_only_gltf_files_are_converted():
    assert gltf_light_units("a/b.glb") == gltf_light_units("x.gltf") == pytest.approx(1 / math.pi)
    assert gltf_light_units("x.fbx") == gltf_light_units(None) == 1.0
