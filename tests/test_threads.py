"""Jobs as threads of one process: each job's prints reach its own log, nobody else's."""

import sys
import threading

from shockbed.threads import output_to


def test_each_thread_prints_into_its_own_log(tmp_path, capsys):
    start = threading.Barrier(2)

    def job(name):
        with open(tmp_path / f"{name}.log", "w") as fh, output_to(fh):
            start.wait()              # both redirections are active at once
            for i in range(200):
                print(f"{name} {i}")
            print(f"{name} warning", file=sys.stderr)

    threads = [threading.Thread(target=job, args=(n,)) for n in ("a", "b")]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    print("main thread")
    for name, other in (("a", "b"), ("b", "a")):
        lines = (tmp_path / f"{name}.log").read_text().splitlines()
        assert lines[:200] == [f"{name} {i}" for i in range(200)]
        assert lines[200:] == [f"{name} warning"]
        assert not any(line.startswith(other) for line in lines)
    assert capsys.readouterr().out == "main thread\n"


def test_nested_redirection_restores_the_outer_log(tmp_path):
    with open(tmp_path / "outer.log", "w") as outer, output_to(outer):
        with open(tmp_path / "inner.log", "w") as inner, output_to(inner):
            print("inner")
        print("outer")
    assert (tmp_path / "inner.log").read_text() == "inner\n"
    assert (tmp_path / "outer.log").read_text() == "outer\n"
