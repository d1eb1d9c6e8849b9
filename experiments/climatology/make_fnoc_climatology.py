#!/usr/bin/python3
"""A 12-month climatology of the FNOC monthly winds (Debian ferret-datasets,
/usr/share/ferret-vis/data/monthly_navy_winds.cdf: 132 monthly means, Jan 1980 - Dec 1990, 2.5 degree
global grid) for a climatological year.

Each calendar month's UWND and VWND are averaged over the 11 years (missing values, the file's
-99.9 _FillValue, left out of the mean; a grid point with no value in any year stays missing).
The output holds 14 time steps at mid-month of a nominal year Y (default 1985): December of Y-1,
January to December of Y, January of Y+1, so a run of the year Y interpolates linearly between
monthly means through both ends and the year is cyclic. Same variables, grid and attributes as
the source, so the scene's `forcing.wind.*` keys serve unchanged except the file:

    /usr/bin/python3 make_fnoc_climatology.py OUT.nc [--year 1985]
"""
import argparse
import datetime
import os

import netCDF4
import numpy as np

SOURCE = "/usr/share/ferret-vis/data/monthly_navy_winds.cdf"


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("output")
    parser.add_argument("--year", type=int, default=1985)
    parser.add_argument("--source", default=SOURCE)
    args = parser.parse_args()
    src = netCDF4.Dataset(args.source)
    times = netCDF4.num2date(src["TIME"][:], src["TIME"].units)
    months = np.array([t.month for t in times])
    if len(times) % 12 != 0 or not all(months[k] == k % 12 + 1 for k in range(len(months))):
        raise SystemExit(f"{args.source}: expected whole years of consecutive monthly means")
    climatology = {}
    for name in ("UWND", "VWND"):
        data = np.ma.masked_invalid(src[name][:])  # honours _FillValue / missing_value
        climatology[name] = [data[months == m].mean(axis=0) for m in range(1, 13)]
    steps = [(args.year - 1, 12)] + [(args.year, m) for m in range(1, 13)] + [(args.year + 1, 1)]
    tmp = args.output + ".tmp"
    with netCDF4.Dataset(tmp, "w") as out:
        out.title = "FNOC monthly mean surface winds, 1980-1990 calendar-month climatology"
        out.history = (f"experiments/climatology/make_fnoc_climatology.py from {args.source} "
                       f"(mean of the 11 years per calendar month), nominal year {args.year}")
        out.createDimension("FNOCX", src.dimensions["FNOCX"].size)
        out.createDimension("FNOCY", src.dimensions["FNOCY"].size)
        out.createDimension("TIME", None)
        for axis in ("FNOCX", "FNOCY"):
            var = out.createVariable(axis, "f8", (axis,))
            var.units = src[axis].units
            var[:] = src[axis][:]
        time = out.createVariable("TIME", "f8", ("TIME",))
        time.units = "hours since 1900-01-01 00:00:00"
        time.calendar = "standard"
        mid_month = []
        for year, month in steps:
            first = datetime.datetime(year, month, 1)
            following = datetime.datetime(year + (month == 12), month % 12 + 1, 1)
            mid_month.append(first + (following - first) / 2)
        time[:] = netCDF4.date2num(mid_month, time.units, time.calendar)
        for name in ("UWND", "VWND"):
            var = out.createVariable(name, "f4", ("TIME", "FNOCY", "FNOCX"), fill_value=-99.9)
            var.units = "m/s"
            var.long_name = src[name].long_name + " (1980-1990 calendar-month mean)"
            for k, (year, month) in enumerate(steps):
                var[k] = climatology[name][month - 1]
    os.replace(tmp, args.output)


if __name__ == "__main__":
    main()
