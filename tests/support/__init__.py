"""What the tests share: references written from the issues, checkout helpers, paths, fixtures."""
