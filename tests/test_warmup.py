"""The kernel cache filled in child processes (shockbed.warmup.warm_in_children)."""

import pytest

from shockbed import warmup


class _Child:
    def __init__(self, args, code):
        self.args, self.code = args, code

    def wait(self):
        return self.code


def _fake_popen(calls, code_of):
    def popen(args):
        calls.append(args)
        return _Child(args, code_of(args))
    return popen


def test_children_warm_every_level_once_then_the_marker_skips_them(tmp_path, monkeypatch):
    marker = tmp_path / "cache" / "warmed"
    monkeypatch.setattr(warmup, "warmed_marker", lambda: marker)
    calls = []
    monkeypatch.setattr(warmup.subprocess, "Popen", _fake_popen(calls, lambda a: 0))
    warmup.warm_in_children("py")
    levels = sorted(a.split("=", 1)[1] for args in calls for a in args if a.startswith("--level="))
    assert levels == sorted(warmup.LEVEL_OVERRIDES)          # every level, in two children
    assert len(calls) == 2 and all(args[:4] == ["py", "-m", "shockbed.cli", "warm"]
                                   for args in calls)
    assert marker.exists()
    warmup.warm_in_children("py")
    assert len(calls) == 2                                   # done: no child started again


def test_a_failed_child_names_its_levels_and_leaves_no_marker(tmp_path, monkeypatch):
    marker = tmp_path / "warmed"
    monkeypatch.setattr(warmup, "warmed_marker", lambda: marker)
    monkeypatch.setattr(warmup.subprocess, "Popen", _fake_popen(
        [], lambda args: 3 if "--level=deformable" in args else 0))
    with pytest.raises(RuntimeError, match="deformable exited with 3"):
        warmup.warm_in_children("py")
    assert not marker.exists()


def test_the_marker_lives_in_the_source_named_cache_folder():
    from numba import config

    assert str(warmup.warmed_marker()).startswith(str(config.CACHE_DIR))
