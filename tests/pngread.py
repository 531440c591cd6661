"""read_png: 8-bit RGB or RGBA PNG -> (h, w, channels) uint8 numpy array, decoded by GDAL's PNG
driver (libpng; Debian's python3-gdal, which the DEM tests use too). A decoder in Python, pixel by
pixel for the average and Paeth filters, took 0.5-0.6 s a 256 x 256 image: most of the browser
test's time."""
import numpy as np
from osgeo import gdal

gdal.UseExceptions()


def read_png(path):
    with open(path, "rb") as f:
        assert f.read(8) == b"\x89PNG\r\n\x1a\n", f"{path}: not a PNG"
    ds = gdal.OpenEx(str(path), gdal.OF_RASTER, allowed_drivers=["PNG"])
    bands = [ds.GetRasterBand(i + 1) for i in range(ds.RasterCount)]
    assert ds.RasterCount in (3, 4) and all(b.DataType == gdal.GDT_Byte for b in bands), \
        f"{path}: unsupported PNG (not 8-bit RGB or RGBA)"
    return np.ascontiguousarray(np.moveaxis(ds.ReadAsArray(), 0, -1))
