"""``python -m repro.book SRC_DIR``: lay out the book's Sphinx source (``make book``)."""

import sys

from repro.book import main

sys.exit(main())
