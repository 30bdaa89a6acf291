"""Device info in a result: renderer facts from the caps, machine facts, versions, environment."""

from types import SimpleNamespace

from tessera.bench import device


def test_device_info_fills_every_schema_field(monkeypatch):
    monkeypatch.setenv("LP_NUM_THREADS", "3")
    monkeypatch.delenv("GALLIUM_DRIVER", raising=False)
    caps = SimpleNamespace(vendor="Mesa", renderer="llvmpipe (LLVM 15.0.6, 256 bits)", gl_version="4.5 Mesa",
                           glsl_version="4.50", software=True)
    info = device.device_info(caps, "headless-egl")
    assert info["renderer"] == caps.renderer and info["software"] is True and info["context"] == "headless-egl"
    assert info["environment"] == {"LP_NUM_THREADS": "3"}
    assert info["packages"]["tessera"] != "not installed" and info["packages"]["moderngl"].count(".") >= 1
    assert len(info["load_average"]) == 3
    assert info["cpu"] and info["os"] and info["python"].count(".") == 2 and info["cpu_count"] >= 1


def test_cpu_model_reads_proc_cpuinfo(monkeypatch, tmp_path):
    fake = tmp_path / "cpuinfo"
    fake.write_text("processor\t: 0\nvendor_id\t: GenuineIntel\nmodel name\t: Test CPU @ 3.00GHz\n")
    real_path = device.Path
    monkeypatch.setattr(device, "Path", lambda p: fake if p == "/proc/cpuinfo" else real_path(p))
    assert device.cpu_model() == "Test CPU @ 3.00GHz"
