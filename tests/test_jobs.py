"""The rules' run: blocks (shockbed.jobs), called as Snakemake calls them: named lists in."""

import pytest
from helpers.files import truncated_run_file
from snakemake.iocontainers import Namedlist

from shockbed import jobs


def test_an_unreadable_run_file_is_a_one_line_job_error(tmp_path):
    # a threaded Snakemake stalls on SystemExit: the job raises an ordinary exception whose
    # message is the one line, and the log holds that line and no traceback
    bad = truncated_run_file(tmp_path)
    log = tmp_path / "logs" / "metrics.log"
    out = tmp_path / "metrics" / "runs.csv"
    with pytest.raises(jobs.JobError) as err:
        jobs.metrics(Namedlist(fromdict={"runs": [str(bad)]}), Namedlist([str(out)]),
                     Namedlist(fromdict={"study": "production"}), Namedlist([str(log)]))
    line = f"error: {bad}: cannot be read as a netCDF run file"
    assert str(err.value).startswith(line) and "\n" not in str(err.value)
    assert log.read_text().startswith(line) and "Traceback" not in log.read_text()
    assert not out.exists()


def test_a_job_that_writes_a_png_draws_and_takes_the_plot_lock():
    assert jobs._draws(["a/fig07.png", "a/fig07.pdf"])
    assert not jobs._draws(["a/runs/N2_L037.nc"])
