"""The rules' run: blocks (shockbed.jobs), called as Snakemake calls them: named lists in."""

import pytest
from helpers.files import truncated_run_file
from snakemake.iocontainers import Namedlist

from shockbed import jobs


def _metrics_job(bad, out, log):
    jobs.metrics(Namedlist(fromdict={"runs": [str(bad)]}), Namedlist([str(out / "runs.csv")]),
                 Namedlist(fromdict={"study": "production"}), Namedlist([str(log)]))


def _figure_job(bad, out, log):
    jobs.figure(Namedlist(fromdict={"runs": [str(bad)], "code": []}),
                Namedlist(fromdict={"png": str(out / "fig04.png"), "pdf": str(out / "fig04.pdf")}),
                Namedlist(fromdict={"number": 4, "note": "", "digitised_dir": str(out / "none")}),
                Namedlist([str(log)]))


@pytest.mark.parametrize("job", [_metrics_job, _figure_job])
def test_an_unreadable_run_file_is_a_one_line_job_error(tmp_path, job):
    # a threaded Snakemake stalls on SystemExit: the job raises an ordinary exception whose
    # message is the one line Snakemake reports, the log holds that line and no traceback,
    # and nothing is written
    bad = truncated_run_file(tmp_path)
    log, out = tmp_path / "logs" / "rule.log", tmp_path / "out"
    with pytest.raises(jobs.JobError) as err:
        job(bad, out, log)
    line = f"error: {bad}: cannot be read as a netCDF run file"
    message = str(err.value)
    assert message.startswith(line) and "\n" not in message
    assert "delete it and rerun" in message
    assert log.read_text().startswith(line) and "Traceback" not in log.read_text()
    assert not out.exists()


def test_any_other_failure_keeps_its_traceback_in_the_log(tmp_path):
    log = tmp_path / "rule.log"
    with pytest.raises(ZeroDivisionError):
        with jobs.logged(log):
            print("before")
            1 / 0
    text = log.read_text()
    assert text.startswith("before\n") and "Traceback" in text and "ZeroDivisionError" in text


def test_a_job_that_writes_a_png_draws_and_takes_the_plot_lock():
    assert jobs._draws(["a/fig07.png", "a/fig07.pdf"])
    assert not jobs._draws(["a/runs/N2_L037.nc"])
