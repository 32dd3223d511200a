"""Full-vehicle studies: cleat, drawbar, cornering, multipass. Each returns a result dict (SI,
units in the keys) and can write CSV + PNG; the CLI (``rigidring vehicle ...``) wraps them.
Import the study functions from their modules (``vehicle.studies.cornering``, ...)."""
