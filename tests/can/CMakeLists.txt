# Tests of the can module.
