"""The compile cache of generated C code (``refine/native.py``)."""
import ctypes
from pathlib import Path
import shutil
import subprocess

import pytest

from wmr_pymoo.refine import native

SOURCE = "double answer(double x) { return 2.0 * x + 1.0; }\n"


@pytest.fixture
def cache(tmp_path, monkeypatch):
    monkeypatch.setenv("WMR_PYMOO_CACHE", str(tmp_path / "cache"))
    monkeypatch.setenv("WMR_PYMOO_COMPILE", "1")
    monkeypatch.delenv("CC", raising=False)
    return tmp_path / "cache"


needs_compiler = pytest.mark.skipif(shutil.which("cc") is None and shutil.which("gcc") is None,
                                    reason="no C compiler")


@needs_compiler
def test_a_library_is_compiled_once_and_then_found_in_the_cache(cache, monkeypatch):
    path = native.shared_library(SOURCE, "answer")
    assert path is not None and path.startswith(str(cache))
    f = ctypes.CDLL(path).answer
    f.restype, f.argtypes = ctypes.c_double, [ctypes.c_double]
    assert f(20.0) == 41.0

    def no_compiler(*args, **kwargs):  # a second build would call the compiler
        raise AssertionError("compiled again")

    monkeypatch.setattr(subprocess, "run", no_compiler)
    assert native.shared_library(SOURCE, "answer") == path
    # another source is another library (named by its hash), so it needs the compiler
    with pytest.raises(AssertionError, match="compiled again"):
        native.shared_library(SOURCE + "\n", "answer")


@needs_compiler
def test_the_linker_arguments_are_part_of_the_library_s_name(cache):
    # the same source linked differently is another library (the KKT solver is linked to LAPACK)
    plain = native.shared_library(SOURCE, "answer")
    linked = native.shared_library(SOURCE, "answer", link=("-lm",))
    assert plain is not None and linked is not None and plain != linked
    assert sorted(p.name for p in cache.iterdir()) == sorted([Path(plain).name, Path(linked).name])
    assert native.shared_library("int main_(void) { return 0; }\n", "unlinked", link=("-lno-such-library-wmr",)) is None


@needs_compiler
def test_a_failed_compilation_gives_none_and_leaves_no_file(cache):
    assert native.shared_library("this is not C", "broken") is None
    assert [p.name for p in cache.iterdir()] == []  # no library, no temporary build directory


def test_compilation_turned_off_or_without_compiler_gives_none(cache, monkeypatch):
    monkeypatch.setenv("WMR_PYMOO_COMPILE", "0")
    assert native.compiler() is None
    assert native.shared_library(SOURCE, "answer") is None
    monkeypatch.setenv("WMR_PYMOO_COMPILE", "1")
    monkeypatch.setenv("CC", "no-such-compiler-wmr")
    assert native.compiler() is None
    assert native.shared_library(SOURCE, "answer") is None
    assert not cache.exists()


def test_cache_directory_follows_the_environment(monkeypatch, tmp_path):
    monkeypatch.delenv("WMR_PYMOO_CACHE", raising=False)
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path))
    assert native.cache_dir() == tmp_path / "wmr_pymoo"
    monkeypatch.setenv("WMR_PYMOO_CACHE", str(tmp_path / "x"))
    assert native.cache_dir() == tmp_path / "x"


def test_the_documented_off_values_turn_compilation_off(monkeypatch):
    for value in ("0", "no", "False", " OFF "):
        monkeypatch.setenv("WMR_PYMOO_COMPILE", value)
        assert native.compiler() is None
