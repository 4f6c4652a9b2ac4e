"""wheelhop.analysis: the studies (:mod:`wheelhop.analysis.studies`) and, apart from them, the
command line (:mod:`wheelhop.analysis.cli`)."""
