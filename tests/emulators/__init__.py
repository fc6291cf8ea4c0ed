"""Protocol-level emulators and helpers shared by the driver tests (never mocks of our classes)."""
