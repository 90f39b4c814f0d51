//! Nothing: the end-to-end tests are the files in `tests/`, each a test binary of its own (cargo needs a library target for a package of tests alone).
