# Tests of the rt module.
