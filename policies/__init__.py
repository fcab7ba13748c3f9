"""Learned reference policies (torch; install the ``policy`` extra). Importing this package
alone imports no torch: ``policies.cli`` registers ``insertbench train`` without it."""
