"""The test suite; its folders mirror the tdsim package, shared helpers live in tests.support."""
