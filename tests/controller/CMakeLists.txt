# Tests of the controller module.
