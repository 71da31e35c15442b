"""Target-neutral technique templates (one folder per technique); data, imported only as a resource root."""
