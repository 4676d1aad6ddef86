# Tests of the server module.
