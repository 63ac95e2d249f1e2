"""Development tools, never used by the report: fake_validation writes fixture validation files."""
