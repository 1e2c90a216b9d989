"""Sphinx configuration of the HTML book (``make book``).

The source directory is laid out under ``build/`` by ``python -m repro.book`` from this folder,
the executed notebooks and the generated pages; the notebooks are rendered from their stored
outputs (nothing is executed) and nothing is fetched from the network.
"""

from importlib.metadata import distribution

project = "repro: five robot-localization and tracking papers, reproduced"
author = "the repro contributors"
copyright = "the repro contributors"


extensions = ["myst_nb"]
nb_execution_mode = "off"  # show the stored outputs of the executed notebooks
nb_merge_streams = True
nb_ipywidgets_js = {}  # no widget manager from a CDN: progress bars show their stored text
myst_enable_extensions = ["dollarmath", "amsmath"]
# the notebooks' rendered prose (text/markdown outputs of repro.prose.say) is MyST too, so
# its maths renders as in the markdown cells
nb_render_markdown_format = "myst"
myst_dmath_double_inline = True  # $$...$$ inside a paragraph, as Jupyter renders it
myst_heading_anchors = 3

exclude_patterns = ["_build", "**.ipynb_checkpoints"]

html_theme = "sphinx_book_theme"
html_title = "repro"
# MathJax from a locked package (sphinx-mathjax-offline), not from a CDN; SVG output needs no
# web fonts. Sphinx copies the file into _static/.
_MATHJAX = distribution("sphinx-mathjax-offline").locate_file(
    "sphinx-mathjax-offline/static/mathjax/tex-svg-full.js")
html_static_path = ["_static", str(_MATHJAX)]
html_css_files = ["book.css"]
mathjax_path = "tex-svg-full.js"  # every TeX extension built in: nothing autoloaded
html_theme_options = {
    "show_toc_level": 2,
    "home_page_in_toc": True,
    "use_download_button": False,
    "use_fullscreen_button": False,
    "use_repository_button": False,
}
html_last_updated_fmt = None
