#!/usr/bin/python3
"""Write the Debian-shipped Jacksboro DEM as a georeferenced GeoTIFF (GDAL's Python bindings).

The DEM comes as a numpy .npz in python-matplotlib-data (see README.md next to this file),
which no GIS tool and not `hpmseis profile` can read. This script writes it as a GeoTIFF with
the corrected georeference of make_profiles.py, so that the whole path of a real DEM can be
followed with hpmseis's own tools:

    /usr/bin/python3 samples/terrain/make_dem.py out/dem/jacksboro.tif
    hpmseis profile out/dem/jacksboro.tif --from -84.246667,36.203333 \\
        --to -84.18339,36.184184 --step 75 --out out/dem/jacksboro_crossmtn.csv

What the GeoTIFF holds
  * band 1: the 344 x 403 int16 elevations exactly as stored in the .npz, unit "m";
  * CRS EPSG:4326 (WGS 84, longitude/latitude; the DEM's datum is undocumented, NAD83 and
    WGS84 differ by about 1 m here, far below the 75 x 92 m pixels);
  * geotransform: west edge -84.41375, north edge 36.44625 (the stored 'ymax'; the stored
    'ymin' is wrong, see make_profiles.py, GEOREFERENCE), pixels 1/1200 degree (3 arc-seconds),
    pixel-is-area, so pixel centres fall on whole multiples of 3 arc-seconds;
  * metadata: the source file, its sha256, the Debian package and version, the correction.

The landmark checks of make_profiles.py (Cross Mountain, Jacksboro, Norris Dam) run on the
.npz first, and the written file is read back through GDAL and checked against the array and
the georeference before the script reports success. An existing output file is kept unless
--overwrite is given. Deterministic: the same bytes on every run.
"""

import argparse
import os
import sys

import numpy as np

sys.dont_write_bytecode = True  # no __pycache__ next to the samples
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import make_profiles as mp  # noqa: E402  the DEM reader and its georeference checks

try:
    from osgeo import gdal, osr
except ImportError:
    sys.exit("make_dem.py: error: GDAL's Python bindings are missing; install the Debian package "
             "python3-gdal (scripts/install-deps.sh does) and run this script with /usr/bin/python3")


def write_geotiff(dem, elevation, path, metadata):
    """Writes band 1 = elevation (int16) with the DEM's geotransform and EPSG:4326, atomically."""
    driver = gdal.GetDriverByName("GTiff")
    tmp = path + ".tmp"
    ds = driver.Create(tmp, dem.ncols, dem.nrows, 1, gdal.GDT_Int16,
                       options=["COMPRESS=DEFLATE", "PREDICTOR=2", "TILED=NO"])
    if ds is None:
        sys.exit("make_dem.py: error: GDAL cannot create %s: %s" % (tmp, gdal.GetLastErrorMsg()))
    # Pixel/line (P, L) -> (lon, lat): lon = west + P dlon, lat = north - L dlat (pixel corners).
    ds.SetGeoTransform([dem.west, dem.dlon, 0.0, dem.north, 0.0, -dem.dlat])
    srs = osr.SpatialReference()
    srs.ImportFromEPSG(4326)
    ds.SetProjection(srs.ExportToWkt())
    ds.SetMetadata(metadata)
    ds.SetMetadataItem("AREA_OR_POINT", "Area")
    band = ds.GetRasterBand(1)
    band.SetUnitType("m")
    band.SetDescription("elevation")
    band.WriteArray(elevation)
    band.FlushCache()
    ds = None  # closes and writes the file
    os.replace(tmp, path)


def check_written(dem, elevation, path):
    """Reads the file back through GDAL: same pixels, geotransform and CRS as intended."""
    ds = gdal.Open(path)
    assert ds is not None, "GDAL cannot reopen " + path
    back = ds.GetRasterBand(1).ReadAsArray()
    assert back.dtype == np.int16 and np.array_equal(back, elevation), "pixels differ"
    gt = ds.GetGeoTransform()
    assert gt == (dem.west, dem.dlon, 0.0, dem.north, 0.0, -dem.dlat), gt
    srs = ds.GetSpatialRef()
    assert srs is not None and srs.IsGeographic() and srs.GetAuthorityCode(None) == "4326"
    assert ds.GetRasterBand(1).GetUnitType() == "m"
    # The DEM maximum (Cross Mountain) at the pixel centre the georeference gives it.
    r, c = np.unravel_index(np.argmax(back), back.shape)
    lon = gt[0] + (c + 0.5) * gt[1]
    lat = gt[3] + (r + 0.5) * gt[5]
    name, lat_summit, lon_summit, _ = mp.LANDMARKS[0]
    assert abs(lat - lat_summit) < dem.dlat and abs(lon - lon_summit) < dem.dlon, name
    return lon, lat, int(back[r, c])


def main():
    ap = argparse.ArgumentParser(description="Write the Jacksboro DEM of python-matplotlib-data as "
                                 "a GeoTIFF (EPSG:4326) that hpmseis profile and GIS tools read.")
    ap.add_argument("output", help="GeoTIFF file to write, e.g. out/dem/jacksboro.tif")
    ap.add_argument("--overwrite", action="store_true", help="replace an existing output file")
    args = ap.parse_args()

    if os.path.lexists(args.output) and not args.overwrite:
        sys.exit("make_dem.py: error: %s exists; give --overwrite to replace it or choose "
                 "another file" % args.output)
    folder = os.path.dirname(os.path.abspath(args.output))
    if not os.path.isdir(folder):
        os.makedirs(folder)

    dem = mp.Dem(mp.DEM_PATH)
    for line in mp.check_landmarks(dem):  # asserts the georeference on the .npz
        print("  check: " + line)
    with np.load(mp.DEM_PATH) as d:
        elevation = d["elevation"]
    assert elevation.dtype == np.int16 and elevation.shape == (dem.nrows, dem.ncols)

    version = mp.package_version()
    metadata = {
        "SOURCE_FILE": mp.DEM_PATH,
        "SOURCE_SHA256": mp.sha256(mp.DEM_PATH),
        "SOURCE_PACKAGE": "%s %s (Debian 12), matplotlib sample data" % (mp.DEB_PACKAGE, version),
        "SOURCE_ORIGIN": "not documented by matplotlib or Debian (samples/terrain/README.md)",
        "GEOREFERENCE": ("west %.5f, east %.5f, north %.5f, south %.5f deg; the file's stored "
                         "ymin %.5f is wrong (sign slip), north edge = stored ymax; checked "
                         "against Cross Mountain, Jacksboro and Norris Dam"
                         % (dem.west, dem.east, dem.north, dem.south, dem.stored["ymin"])),
        "DATUM_NOTE": "undocumented; EPSG:4326 assumed (NAD83 and WGS84 differ by ~1 m here)",
        "GENERATED_BY": "samples/terrain/make_dem.py",
    }
    write_geotiff(dem, elevation, args.output, metadata)
    lon, lat, z = check_written(dem, elevation, args.output)
    print("wrote %s: %d x %d int16 pixels (m), EPSG:4326, %.5f..%.5f E, %.5f..%.5f N; maximum "
          "%d m at %.6f, %.6f (Cross Mountain)"
          % (args.output, dem.ncols, dem.nrows, dem.west, dem.east, dem.south, dem.north, z,
             lon, lat))


if __name__ == "__main__":
    main()
