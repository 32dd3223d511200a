"""Package data of the FE tire: the calibrated material set (hlfs_calibrated.json)."""
