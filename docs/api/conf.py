"""Sphinx configuration of ergimit's API reference (docs/api): the docstrings of the public modules.

    python -m sphinx -W -b html docs/api build/api
"""

import ergimit

project = "ergimit"
release = version = ergimit.__version__
extensions = ["sphinx.ext.autodoc", "sphinx.ext.napoleon"]
napoleon_google_docstring = False
napoleon_numpy_docstring = True
napoleon_use_rtype = False
autodoc_member_order = "bysource"
autodoc_typehints = "none"          # the docstrings say the types
autodoc_default_options = {"members": True, "undoc-members": False}
html_theme = "alabaster"
exclude_patterns = ["_build"]
nitpicky = False
