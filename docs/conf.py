"""Sphinx configuration of emdamper's documentation (built offline, warnings are errors)."""

from __future__ import annotations

import os
import sys
from pathlib import Path

import emdamper

HERE = Path(__file__).parent
sys.path.insert(0, str(HERE / "_ext"))
os.environ.setdefault("MPLBACKEND", "Agg")

project = "emdamper"
author = "emdamper developers"
copyright = "2026, emdamper developers"
version = release = emdamper.__version__

extensions = [
    "sphinx.ext.autodoc",
    "sphinx.ext.autosummary",
    "sphinx.ext.mathjax",
    "sphinx.ext.viewcode",
    "numpydoc",
    # The user guide and the development pages are Markdown, readable on the
    # repository's page as they stand.
    "myst_parser",
    "sphinx_gallery.gen_gallery",
    # MathJax's files copied into the site: equations render without a network.
    "sphinx-mathjax-offline",
    "cli_reference",
    "public_names",
]

templates_path = ["_templates"]
source_suffix = {".rst": "restructuredtext", ".md": "markdown"}
myst_heading_anchors = 3
myst_enable_extensions = ["dollarmath"]
exclude_patterns = ["_build", "generated_examples/*.ipynb", "generated_examples/*.py"]

# A broken cross-reference is an error. Names outside the project (numpy's,
# Python's) are not resolved offline: no inventory is downloaded.
nitpicky = True
nitpick_ignore_regex = [
    (r"py:.*", r"(numpy|scipy|matplotlib|control|xarray|sympy|pint|numba)(\..*)?"),
    (r"py:.*", r"(collections\.abc|typing|pathlib|os|io|datetime|argparse|dataclasses)\..*"),
]

autosummary_generate = True
autosummary_imported_members = False
autodoc_default_options = {"members": True, "inherited-members": False}
autodoc_typehints = "none"
numpydoc_show_class_members = False
# Parameter types stay text ("float or numpy.ndarray"): their meaning and
# unit are in the description.
numpydoc_xref_param_type = False

sphinx_gallery_conf = {
    "examples_dirs": str(HERE.parent / "examples"),
    "gallery_dirs": "generated_examples",
    "filename_pattern": r"/plot_",
    "download_all_examples": False,
    "remove_config_comments": True,
    "within_subsection_order": "FileNameSortKey",
    "abort_on_example_error": True,
    "matplotlib_animations": False,
}

html_theme = "pydata_sphinx_theme"
html_title = f"emdamper {release}"
html_theme_options = {
    "navigation_with_keys": False,
    "show_toc_level": 2,
    "footer_start": ["copyright"],
    "footer_end": [],
}
html_static_path: list[str] = []
html_show_sourcelink = False
