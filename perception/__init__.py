"""Perception: point clouds → descriptors → Local-HDP open-ended category recognition.

Thesis chapter 4 and §6.4.1–6.4.2. Modules, one job each: ``io`` (PCD/PLY/XYZ,
LZF), ``segmentation`` (table-top scenes), ``keypoints`` (voxel grid, normals),
``reference_frame`` (PCA + GOOD signs), ``spin_image``, ``good`` (GOOD and the
pinpoint descriptor), ``features`` (the feature layer of one view), ``bow``
(dictionary), ``hdp`` (online HDP), ``lda`` (online LDA), ``local_hdp``,
``peers``, ``agent`` (teach / ask / correct on views, persistence),
``synthetic`` (labelled procedural views), ``teacher`` (simulated teacher) and
``evaluate`` (offline CV, open-ended runs, plots).
"""
