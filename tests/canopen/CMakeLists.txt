# Tests of the canopen module.
