"""Device info in a result: renderer facts from the caps, machine facts, versions, environment."""

from types import SimpleNamespace

import pytest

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


def test_proc_stat_busy_sums_only_the_usable_cpus(monkeypatch, tmp_path):
    fake = tmp_path / "stat"
    #            user nice system idle iowait irq softirq steal
    fake.write_text("cpu  900 0 900 900 0 0 0 0 0 0\n"
                    "cpu0 100 10 50 1000 40 1 2 7 0 0\n"
                    "cpu1 200 0 100 1000 0 0 0 3 0 0\n"
                    "cpu2 9999 0 9999 0 0 0 0 0 0 0\n"
                    "intr 12345\n")
    real_path = device.Path
    monkeypatch.setattr(device, "Path", lambda p: fake if p == "/proc/stat" else real_path(p))
    monkeypatch.setattr(device.os, "sysconf", lambda name: 100)
    busy, steal = device._proc_stat_busy([0, 1])
    assert busy == pytest.approx((100 + 10 + 50 + 1 + 2 + 7 + 200 + 100 + 3) / 100)  # idle and iowait excluded
    assert steal == pytest.approx(0.10)
    assert device._proc_stat_busy([5]) == (None, None)  # CPUs /proc/stat does not list: unknown, not idle


def test_other_processes_cpu_time_is_measured_and_ours_is_not(monkeypatch):
    """A child process spinning while we sleep shows as other processes' time; our own spin does not."""
    import subprocess
    import sys
    import time

    start = device.CpuUsage.now()
    spin = subprocess.Popen([sys.executable, "-c", "import time\nend = time.time() + 0.6\nwhile time.time() < end: pass"])
    spin.wait(timeout=30)
    end_own = time.process_time() + 0.4
    while time.process_time() < end_own:
        pass
    busy = device.CpuUsage.now().busy_since(start)
    assert busy["own_cpu_s"] >= 0.35
    # >= 0.4 of the child's 0.6 s (a loaded machine may give it less); other helpers may add more
    assert busy["other_cpu_s"] >= 0.4 and busy["cpus"] >= 1
    assert 0 < busy["other_cpu_share"] <= 1.0 + 1e-6 and len(busy["load_average_start"]) == 3
