"""Files in and out: ``result.h5`` (H5MD; :mod:`~demwarp.io.schema` names its layout, :mod:`~demwarp.io.h5md`
writes it, :mod:`~demwarp.io.reader` reads it), ParaView output (:mod:`~demwarp.io.paraview`), exact checkpoints
(:mod:`~demwarp.io.checkpoint`) and grain files (:mod:`~demwarp.io.grain_files`)."""
