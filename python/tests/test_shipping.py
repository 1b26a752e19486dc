"""The package as shipped to an existing cluster: its zip depends on the sources alone (so its
plugins' name does), and installing a zip replaces the modules of the version installed
before, not only the package's __init__."""

import os
import subprocess
import sys
import textwrap

from conftest import PYTHON_DIR
from lamfin_sweep.shipping import PACKAGE_DIR, is_package_plugin, package_zip, plugin_name


def sources(directory, value):
    directory.mkdir(exist_ok=True)
    (directory / "__init__.py").write_text('"""A stand-in of the package."""\n')
    (directory / "mod.py").write_text(f"VALUE = {value}\n")
    return directory


def test_zip_and_name_depend_on_the_sources_alone(tmp_path):
    a = sources(tmp_path / "a", 1)
    first = package_zip(a)
    os.utime(a / "mod.py", (1e9, 1e9))  # another mtime (2001), the same source
    same = package_zip(sources(tmp_path / "b", 1))
    assert package_zip(a) == first == same
    assert plugin_name(package_zip(sources(tmp_path / "c", 2))) != plugin_name(first)
    assert plugin_name(package_zip()).startswith("lamfin_sweep-")
    assert plugin_name(package_zip(PACKAGE_DIR)) == plugin_name(package_zip())


def test_plugin_names_of_the_package():
    assert is_package_plugin(plugin_name(package_zip()))
    assert is_package_plugin("/tmp/tmpmrku17mo/lamfin_sweep.zip73e1ba3f-28db-42d6-876a-96b096ef3981")
    assert not is_package_plugin("shuffle")
    assert not is_package_plugin("/tmp/other.zip73e1ba3f-28db-42d6-876a-96b096ef3981")


def test_install_replaces_the_modules_of_the_version_before(tmp_path):
    """In a process of its own (installing replaces this process's lamfin_sweep)."""
    old, new = package_zip(sources(tmp_path / "old", 1)), package_zip(sources(tmp_path / "new", 2))
    (tmp_path / "old.zip").write_bytes(old)
    (tmp_path / "new.zip").write_bytes(new)
    script = textwrap.dedent(f"""
        import sys
        from pathlib import Path
        from lamfin_sweep.shipping import install, plugin_name
        old, new = Path({str(tmp_path / "old.zip")!r}).read_bytes(), Path({str(tmp_path / "new.zip")!r}).read_bytes()
        sys.path.remove({str(PYTHON_DIR)!r})  # the workers' case: the package only as shipped
        install(old, {str(tmp_path)!r})
        import lamfin_sweep.mod
        assert lamfin_sweep.mod.VALUE == 1, lamfin_sweep.mod.VALUE
        install(new, {str(tmp_path)!r})
        import lamfin_sweep.mod
        assert lamfin_sweep.mod.VALUE == 2, lamfin_sweep.mod.VALUE
        assert lamfin_sweep.__file__.startswith({str(tmp_path)!r} + "/" + plugin_name(new)), lamfin_sweep.__file__
        assert not any(p.endswith(plugin_name(old) + ".zip") for p in sys.path), sys.path
    """)
    done = subprocess.run([sys.executable, "-c", script], cwd=tmp_path, env={"PYTHONPATH": str(PYTHON_DIR)},
                          capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
