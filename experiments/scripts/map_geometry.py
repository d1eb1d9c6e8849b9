"""Map geometry for the run figures, with numpy only (no pyproj, no pyshp needed):

  read_shapefile_polygons(path)  rings (lon, lat in degrees) of an ESRI shapefile of polygons
  epsg3413_forward(lon, lat)     WGS 84 lon/lat (degrees) -> EPSG:3413 x, y (m)
  arctic_coastlines(path)        the GSHHG rings north of a latitude, projected to EPSG:3413

EPSG:3413 is the NSIDC sea-ice polar stereographic north: WGS 84 ellipsoid, latitude of true
scale 70 N, central meridian -45. The forward formulas are Snyder (1987), "Map projections: a
working manual", USGS Prof. Paper 1395, eqs. 15-9, 14-15, 21-33, 21-34 and 21-35 (north polar
aspect with a standard parallel). Run as a script, it prints "lon lat x y" for each "lon,lat"
argument so that a test can compare it with the model's MapProjection (PROJ).
"""
import math
import struct
import sys

import numpy as np

WGS84_SEMI_MAJOR_AXIS = 6378137.0  # m
WGS84_INVERSE_FLATTENING = 298.257223563
EPSG3413_TRUE_SCALE_LAT = 70.0  # degrees north
EPSG3413_CENTRAL_MERIDIAN = -45.0  # degrees east

GSHHG_COASTLINES = "/usr/share/cartopy/data/shapefiles/gshhs/c/GSHHS_c_L1.shp"

SHAPE_POLYGON = 5
SHAPE_NULL = 0


class ShapefileError(ValueError):
    pass


def read_shapefile_polygons(path):
    """Returns the rings of every polygon record (shape type 5) of the .shp file as a list of
    (lon, lat) pairs of numpy arrays. The format (ESRI Shapefile Technical Description, 1998): a
    100-byte header (big-endian file code 9994 and file length in 16-bit words; little-endian
    version 1000 and shape type), then records of a big-endian (number, content length) header
    and a little-endian content: shape type, bounding box, number of parts and points, the index
    of each part's first point, the points as (x, y) doubles."""
    try:
        with open(path, "rb") as handle:
            blob = handle.read()
    except OSError as error:
        raise ShapefileError(f"{path}: cannot read shapefile ({error.strerror})") from None
    if len(blob) < 100:
        raise ShapefileError(f"{path}: shorter than a shapefile header (100 bytes)")
    file_code, = struct.unpack(">i", blob[0:4])
    file_words, = struct.unpack(">i", blob[24:28])
    version, shape_type = struct.unpack("<ii", blob[28:36])
    if file_code != 9994 or version != 1000:
        raise ShapefileError(f"{path}: not a shapefile (file code {file_code}, version {version})")
    if shape_type != SHAPE_POLYGON:
        raise ShapefileError(f"{path}: shape type {shape_type}, expected polygons (5)")
    end = min(len(blob), 2 * file_words)
    rings = []
    offset = 100
    while offset + 8 <= end:
        record_number, content_words = struct.unpack(">ii", blob[offset:offset + 8])
        content = offset + 8
        offset = content + 2 * content_words
        if offset > end:
            raise ShapefileError(f"{path}: record {record_number} runs past the end of the file")
        record_type, = struct.unpack("<i", blob[content:content + 4])
        if record_type == SHAPE_NULL:
            continue
        if record_type != SHAPE_POLYGON:
            raise ShapefileError(f"{path}: record {record_number} has shape type {record_type}")
        num_parts, num_points = struct.unpack("<ii", blob[content + 36:content + 44])
        parts_at = content + 44
        points_at = parts_at + 4 * num_parts
        if points_at + 16 * num_points > offset:
            raise ShapefileError(f"{path}: record {record_number} holds more points than its length")
        parts = np.frombuffer(blob, dtype="<i4", count=num_parts, offset=parts_at)
        points = np.frombuffer(blob, dtype="<f8", count=2 * num_points, offset=points_at)
        points = points.reshape(num_points, 2)
        bounds = list(parts) + [num_points]
        for first, last in zip(bounds[:-1], bounds[1:]):
            if not 0 <= first <= last <= num_points:
                raise ShapefileError(f"{path}: record {record_number} has bad part indices")
            rings.append((points[first:last, 0].copy(), points[first:last, 1].copy()))
    return rings


def _isometric_colatitude(sin_lat, eccentricity):
    """Snyder eq. 15-9: t = tan(pi/4 - lat/2) / ((1 - e sin lat) / (1 + e sin lat))^(e/2), written
    with sin lat only so that it stays accurate at the pole: tan(pi/4 - lat/2) =
    sqrt((1 - sin lat) / (1 + sin lat))."""
    e_sin = eccentricity * sin_lat
    return np.sqrt((1.0 - sin_lat) / (1.0 + sin_lat)
                   * ((1.0 + e_sin) / (1.0 - e_sin)) ** eccentricity)


def epsg3413_forward(lon_deg, lat_deg):
    """WGS 84 longitude, latitude (degrees) -> EPSG:3413 x, y (m). Arrays or scalars."""
    lon = np.radians(np.asarray(lon_deg, dtype=float))
    lat = np.radians(np.asarray(lat_deg, dtype=float))
    flattening = 1.0 / WGS84_INVERSE_FLATTENING
    eccentricity = math.sqrt(flattening * (2.0 - flattening))
    lat_c = math.radians(EPSG3413_TRUE_SCALE_LAT)
    sin_c = math.sin(lat_c)
    m_c = math.cos(lat_c) / math.sqrt(1.0 - (eccentricity * sin_c) ** 2)  # Snyder eq. 14-15
    t_c = _isometric_colatitude(sin_c, eccentricity)
    rho = WGS84_SEMI_MAJOR_AXIS * m_c * _isometric_colatitude(np.sin(lat), eccentricity) / t_c
    dlon = lon - math.radians(EPSG3413_CENTRAL_MERIDIAN)
    return rho * np.sin(dlon), -rho * np.cos(dlon)  # Snyder eqs. 21-30, 21-31 (north aspect)


def arctic_coastlines(path=GSHHG_COASTLINES, south_limit_deg=30.0):
    """The rings of `path` that reach north of south_limit_deg, projected to EPSG:3413 (m), as
    (x, y, (shore_x, shore_y)): the ring to fill and its shore line to draw. The southern
    hemisphere is left out: the projection runs to infinity at the south pole."""
    projected = []
    for lon, lat in read_shapefile_polygons(path):
        if lat.size < 3 or lat.max() < south_limit_deg:
            continue
        x, y = epsg3413_forward(lon, np.clip(lat, -89.0, 90.0))
        # GSHHG cuts the polygons that cross the antimeridian; the cut is no shore. The shore
        # line (NaN-separated) leaves out the segments that run along lon = +-180.
        on_cut = np.abs(np.abs(lon) - 180.0) < 1e-9
        cut_segment = on_cut[:-1] & on_cut[1:]
        shore_x, shore_y = x.copy(), y.copy()
        if cut_segment.any():
            breaks = np.flatnonzero(cut_segment) + 1
            shore_x = np.insert(shore_x, breaks, np.nan)
            shore_y = np.insert(shore_y, breaks, np.nan)
        projected.append((x, y, (shore_x, shore_y)))
    return projected


def draw_arctic_land(ax, caller, scale=1e3):
    """Fills the GSHHG land and draws its shore under the data of an EPSG:3413 map whose axes are
    in units of `scale` metres (km by default). Returns False, with a warning naming `caller` on
    stderr, when the coastline file cannot be read."""
    try:
        rings = arctic_coastlines()
    except ShapefileError as error:
        print(f"{caller}: warning: no coastlines: {error}", file=sys.stderr)
        return False
    for x, y, shore in rings:
        ax.fill(x / scale, y / scale, facecolor="0.85", edgecolor="none", zorder=0)
        ax.plot(shore[0] / scale, shore[1] / scale, color="0.35", linewidth=0.5, zorder=0)
    return True


if __name__ == "__main__":
    for argument in sys.argv[1:]:
        lon, lat = (float(v) for v in argument.split(","))
        x, y = epsg3413_forward(lon, lat)
        print(f"{lon:.6f} {lat:.6f} {float(x):.4f} {float(y):.4f}")
