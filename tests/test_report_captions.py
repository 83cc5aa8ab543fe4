"""Every report caption is valid reStructuredText (Snakemake renders it with docutils)."""

import io
from pathlib import Path

import docutils.core
import pytest

REPORT = Path(__file__).resolve().parents[1] / "workflow" / "report"


@pytest.mark.parametrize("path", sorted(REPORT.glob("*.rst")), ids=lambda p: p.name)
def test_caption_renders_without_docutils_messages(path):
    messages = io.StringIO()
    docutils.core.publish_doctree(path.read_text(encoding="utf-8"),
                                  settings_overrides={"warning_stream": messages,
                                                      "report_level": 2})
    assert messages.getvalue() == ""
