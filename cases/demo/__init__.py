"""The default job: reduce the embedded component, run a mechanism, compare with full FE."""
