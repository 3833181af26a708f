"""Live tests of the service under hostile load: slow, bounded in time, run in CI."""
