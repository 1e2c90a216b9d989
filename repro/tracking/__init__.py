"""Multi-object tracking with a laser: segmentation, correspondence, applications."""
