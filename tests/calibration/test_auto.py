"""Calibrations made on demand: made once per plant, cached on disk by what makes them, and the
same file again for the same key (no wall budget, so the machine's load cannot change it)."""

from sslcombo.calibration import auto


def test_a_plant_is_calibrated_once_and_then_read_back(tmp_path, monkeypatch):
    monkeypatch.setenv("SSLCOMBO_CACHE", str(tmp_path))
    auto.calibration_for.cache_clear()
    kw = dict(engine="mujoco", plant="varied", plant_seed=12345, field="f180-2006", profile="cmrd2006")
    first = auto.calibration_for(**kw)
    files = list((tmp_path / "calibrations").glob("mujoco-varied-*.toml"))
    assert len(files) == 1
    auto.calibration_for.cache_clear()
    stamp = files[0].stat().st_mtime_ns
    again = auto.calibration_for(**kw)
    assert files[0].stat().st_mtime_ns == stamp  # read back, not made again
    assert again.redirect == first.redirect and again.ball == first.ball and again.kicker == first.kicker
    assert first.measured.plant_seed == 12345 and first.measured.complete
    files[0].write_text("not toml")  # a broken cached file is made again
    auto.calibration_for.cache_clear()
    remade = auto.calibration_for(**kw)
    assert remade.redirect == first.redirect and remade.response == first.response
    auto.calibration_for.cache_clear()
