"""A failing test keeps the logs of the processes it ran with, and its report says where they are."""

import subprocess
import sys
import textwrap

from dexter_testing.processes import ChildProcess, LogWindow

INNER = textwrap.dedent('''
    import pytest

    from dexter_testing.processes import ChildProcess

    @pytest.fixture(scope="module")
    def running():
        child = ChildProcess.python("import time; print('started by the module', flush=True); time.sleep(60)",
                                    "module_node")
        yield child
        child.stop()

    def test_fails_alone():
        assert False, "meant to fail, with no process"

    def ran(text, name):
        child = ChildProcess.python(f"print({text!r})", name)
        child.process.wait(30)
        return child

    def test_fails(running):
        ran("the failing test's node said this", "own_node")
        assert False, "meant to fail"

    def test_passes(running):
        ran("nothing to keep", "passing_node")
''')


def run_inner(folder):
    (folder / "test_inner.py").write_text(INNER)
    return subprocess.run([sys.executable, "-m", "pytest", "-q", "-p", "dexter_testing.pytest_plugin", "-p",
                           "no:cacheprovider", "--rootdir", str(folder), "test_inner.py"],
                          cwd=folder, capture_output=True, text=True, timeout=120)


def test_a_failing_test_keeps_its_node_logs_and_its_report_names_the_folder(tmp_path):
    result = run_inner(tmp_path)
    assert result.returncode == 1, result.stdout + result.stderr
    folder = tmp_path / "test-logs" / "test_inner.py-test_fails"
    logs = sorted(p.name for p in folder.iterdir())
    assert [name.split("-")[0] for name in logs] == ["module_node", "own_node"], logs
    texts = {name.split("-")[0]: (folder / name).read_text() for name in logs}
    assert "started by the module" in texts["module_node"]
    assert "the failing test's node said this" in texts["own_node"]
    assert "node logs" in result.stdout and f"saved in {folder}" in result.stdout, result.stdout


def test_a_passing_test_keeps_no_logs(tmp_path):
    run_inner(tmp_path)
    # test_fails_alone failed too, but ran no process: nothing to keep.
    assert sorted(p.name for p in (tmp_path / "test-logs").iterdir()) == ["test_inner.py-test_fails"]


def test_a_log_window_holds_the_processes_running_at_its_start_and_those_started_after(tmp_path):
    ended = ChildProcess.python("pass", "ended_before")
    ended.stop()
    running = ChildProcess.python("import time; time.sleep(60)", "running_at_start")
    try:
        window = LogWindow()
        later = ChildProcess.python("print('later')", "started_after")
        later.process.wait(30)
        assert [p for p in window.processes() if p in (ended, running, later)] == [running, later]
        copies = window.save(tmp_path / "logs")
        names = [c.name for c in copies]
        assert f"running_at_start-{running.pid}.log" in names and f"started_after-{later.pid}.log" in names
        assert f"ended_before-{ended.pid}.log" not in names
        assert "later" in (tmp_path / "logs" / f"started_after-{later.pid}.log").read_text()
        later.stop()
    finally:
        running.stop()
