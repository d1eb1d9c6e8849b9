#!/usr/bin/python3
"""Compute the project's default ice growth-rate table (month x thickness).

This is NOT the Thorndike et al. (1975) table (its published numbers are not available to the
project). It is computed here by a zero-layer thermodynamic sea-ice model (Semtner 1976, appendix)
with a surface energy balance after Parkinson & Washington (1979), forced by monthly mean 2 m air
temperatures and winds from the IABP 2024 buoys (reanalysis values interpolated to the buoy
positions), see docs/thermodynamics.md for every equation, parameter and source.

Usage (from the repository root; the shipped table is made by exactly this command):
    /usr/bin/python3 experiments/scripts/make_growth_table.py \
        --iabp ../shared/data/iabp-2024 --out data/growth-table/default_growth_table.csv

Prints the forcing, the key numbers and the equilibrium thickness the table implies.
"""

import argparse
import glob
import math
import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import plotting  # noqa: E402

# ---------------------------------------------------------------------------------------------
# Parameters (SI units).  Sources in docs/thermodynamics.md.
STEFAN_BOLTZMANN = 5.67e-8  # W/m^2/K^4
SURFACE_EMISSIVITY = 0.97  # 1, ice and water
SOLAR_CONSTANT = 1361.0  # W/m^2 (Kopp & Lean 2011)
LATITUDE_DEG = 80.0  # deg N, representative latitude of the central Arctic pack
CLOUD_FRACTION = 0.7  # 1, constant assumption (see docs: sensitivity is reported)
RELATIVE_HUMIDITY = 0.9  # 1, assumption as in Parkinson & Washington (1979)
AIR_DENSITY = 1.3  # kg/m^3
AIR_HEAT_CAPACITY = 1004.0  # J/kg/K
SENSIBLE_TRANSFER = 1.75e-3  # 1, bulk transfer coefficient C_H (Parkinson & Washington 1979)
LATENT_TRANSFER = 1.75e-3  # 1, bulk transfer coefficient C_E (Parkinson & Washington 1979)
LATENT_SUBLIMATION = 2.834e6  # J/kg, over ice
LATENT_VAPORISATION = 2.501e6  # J/kg, over water
SURFACE_PRESSURE = 101325.0  # Pa
ICE_CONDUCTIVITY = 2.03  # W/m/K (Maykut & Untersteiner 1971; Semtner 1976)
ICE_DENSITY = 917.0  # kg/m^3
LATENT_FUSION = 3.34e5  # J/kg
VOLUMETRIC_LATENT_HEAT = ICE_DENSITY * LATENT_FUSION  # J/m^3
FREEZING_TEMPERATURE = 273.15 - 1.8  # K, sea water of salinity ~33
MELTING_TEMPERATURE = 273.15  # K, surface of (snow-free) ice
OCEAN_HEAT_FLUX = 2.0  # W/m^2, upward into the ice base (Maykut & Untersteiner 1971 order)
ICE_ALBEDO = 0.60  # 1, bare (snow-free) ice, constant
OCEAN_ALBEDO = 0.10  # 1, open water
SECONDS_PER_DAY = 86400.0

# Thickness levels of the table, m (first = open water).
THICKNESS_LEVELS = [0.0, 0.05, 0.1, 0.2, 0.3, 0.5, 0.75, 1.0, 1.5, 2.0, 2.5, 3.0, 4.0, 5.0, 6.0]

DAYS_IN_MONTH = [31, 28, 31, 30, 31, 30, 31, 31, 30, 31, 30, 31]  # 365-day year of the table
MONTH_NAMES = ["Jan", "Feb", "Mar", "Apr", "May", "Jun", "Jul", "Aug", "Sep", "Oct", "Nov", "Dec"]


def mid_month_day_of_year(month):
    """Day of year (0-based, fractional) of the middle of month (0..11) in a 365-day year."""
    return sum(DAYS_IN_MONTH[:month]) + 0.5 * DAYS_IN_MONTH[month]


# ---------------------------------------------------------------------------------------------
# Forcing from the IABP 2024 buoys.
def month_of_day_of_year_2024(doy):
    """Month index 0..11 for IABP DOY (1.0 = Jan 1 00:00 UTC) in the leap year 2024."""
    days = [31, 29, 31, 30, 31, 30, 31, 31, 30, 31, 30, 31]
    edges = np.cumsum([0] + days)  # day offsets of month starts
    return np.searchsorted(edges, doy - 1.0, side="right") - 1


def read_iabp_monthly(iabp_dir, min_records=100):
    """Per buoy-month means of iTa_2m, measured Ta (QC'd) and wind speed; then means over buoys.

    Records used: valid position 70..90 N, ice concentration >= 0.5 (the buoy is on pack ice),
    no -999 sentinels.  A buoy-month counts if it has at least min_records hourly records.
    """
    per_month = {m: {"iTa": [], "Ta": [], "wind": []} for m in range(12)}
    files = sorted(glob.glob(os.path.join(iabp_dir, "*.csv")))
    if not files:
        sys.exit(f"make_growth_table: no CSV files in {iabp_dir}")
    for path in files:
        d = np.genfromtxt(path, delimiter=",", names=True)
        if d.size < 2:
            continue
        base = (d["Lat"] >= 70.0) & (d["Lat"] <= 90.0) & (d["iIceC"] >= 0.5)
        month = month_of_day_of_year_2024(d["DOY"])
        ita_ok = base & (d["iTa_2m"] > -90.0) & (d["iTa_2m"] < 30.0)
        # Measured Ta: plausible range and within 10 K of the reanalysis (drops broken sensors,
        # e.g. buoy 145803 reads -33 C in August while the reanalysis and its Ts read -1.4 C).
        ta_ok = ita_ok & (d["Ta"] > -60.0) & (d["Ta"] < 15.0) & (np.abs(d["Ta"] - d["iTa_2m"]) < 10.0)
        wind_ok = base & (np.abs(d["iWindE_0Layer"]) < 60.0) & (np.abs(d["iWindN_0Layer"]) < 60.0)
        for m in range(12):
            s = ita_ok & (month == m)
            if s.sum() >= min_records:
                per_month[m]["iTa"].append(d["iTa_2m"][s].mean())
            s = ta_ok & (month == m)
            if s.sum() >= min_records:
                per_month[m]["Ta"].append(d["Ta"][s].mean())
            s = wind_ok & (month == m)
            if s.sum() >= min_records:
                speed = np.hypot(d["iWindE_0Layer"][s], d["iWindN_0Layer"][s])
                per_month[m]["wind"].append(speed.mean())
    return per_month


def fit_annual_harmonic(months, values):
    """Least-squares T(t) = a0 + a1 cos(w t) + b1 sin(w t), t = mid-month day, w = 2 pi / 365."""
    t = np.array([mid_month_day_of_year(m) for m in months])
    w = 2.0 * math.pi / 365.0
    design = np.column_stack([np.ones_like(t), np.cos(w * t), np.sin(w * t)])
    coef, *_ = np.linalg.lstsq(design, np.asarray(values), rcond=None)
    return coef


def harmonic(coef, month):
    w = 2.0 * math.pi / 365.0
    t = mid_month_day_of_year(month)
    return coef[0] + coef[1] * math.cos(w * t) + coef[2] * math.sin(w * t)


# ---------------------------------------------------------------------------------------------
# Radiation and turbulent fluxes (Parkinson & Washington 1979 set).
def saturation_vapour_pressure(temperature, over_ice):
    """Pa; Murray (1967) form used by Parkinson & Washington (1979); temperature in K."""
    a, b = (9.5, 7.66) if over_ice else (7.5, 35.86)
    return 611.0 * 10.0 ** (a * (temperature - 273.16) / (temperature - b))


def daily_mean_clear_sky_shortwave(day_of_year, latitude_deg, vapour_pressure):
    """W/m^2: Zillman (1972) clear-sky surface insolation averaged over 24 h (1-minute steps)."""
    lat = math.radians(latitude_deg)
    declination = math.radians(23.44) * math.cos((172.0 - day_of_year) * 2.0 * math.pi / 365.0)
    hour_angle = (np.arange(1440) + 0.5) / 1440.0 * 2.0 * math.pi - math.pi
    cos_zenith = math.sin(lat) * math.sin(declination) + math.cos(lat) * math.cos(
        declination
    ) * np.cos(hour_angle)
    cos_zenith = np.maximum(cos_zenith, 0.0)
    flux = (SOLAR_CONSTANT * cos_zenith**2) / (
        (cos_zenith + 2.7) * vapour_pressure * 1e-5 + 1.085 * cos_zenith + 0.10
    )
    return float(flux.mean())


def incoming_shortwave(day_of_year, air_temperature):
    e_air = RELATIVE_HUMIDITY * saturation_vapour_pressure(air_temperature, over_ice=True)
    clear = daily_mean_clear_sky_shortwave(day_of_year, LATITUDE_DEG, e_air)
    return clear * (1.0 - 0.6 * CLOUD_FRACTION**3)  # Laevastu (1960) cloud factor


def incoming_longwave(air_temperature):
    """W/m^2: Idso & Jackson (1969) clear sky times Maykut & Church (1973) cloud factor."""
    celsius = air_temperature - 273.15
    clear_emissivity = 1.0 - 0.261 * math.exp(-7.77e-4 * celsius * celsius)
    return (
        clear_emissivity * STEFAN_BOLTZMANN * air_temperature**4 * (1.0 + 0.275 * CLOUD_FRACTION)
    )


def surface_flux_into_surface(surface_temperature, forcing, albedo, over_ice):
    """Net atmospheric heat flux into the surface, W/m^2 (positive warms / melts the surface)."""
    air_temperature, wind, shortwave, longwave = forcing
    e_air = RELATIVE_HUMIDITY * saturation_vapour_pressure(air_temperature, over_ice=True)
    e_surface = saturation_vapour_pressure(surface_temperature, over_ice=over_ice)
    latent_heat = LATENT_SUBLIMATION if over_ice else LATENT_VAPORISATION
    sensible = AIR_DENSITY * AIR_HEAT_CAPACITY * SENSIBLE_TRANSFER * wind * (
        air_temperature - surface_temperature
    )
    latent = (
        AIR_DENSITY
        * latent_heat
        * LATENT_TRANSFER
        * wind
        * 0.622
        * (e_air - e_surface)
        / SURFACE_PRESSURE
    )
    return (
        (1.0 - albedo) * shortwave
        + SURFACE_EMISSIVITY * longwave
        - SURFACE_EMISSIVITY * STEFAN_BOLTZMANN * surface_temperature**4
        + sensible
        + latent
    )


# ---------------------------------------------------------------------------------------------
# Zero-layer ice model (Semtner 1976, appendix): linear temperature profile, no heat storage.
def growth_rate(thickness, forcing):
    """dh/dt in m/s for ice of thickness m (0 = open water at the freezing point)."""
    if thickness <= 0.0:
        # Open water held at the freezing point: all heat lost to the air freezes new ice, all heat
        # gained (plus the ocean heat flux) melts ice; this is the h -> 0 limit of the ice balance.
        net = surface_flux_into_surface(FREEZING_TEMPERATURE, forcing, OCEAN_ALBEDO, False)
        return (-net - OCEAN_HEAT_FLUX) / VOLUMETRIC_LATENT_HEAT

    def balance(ts):  # decreasing in ts
        return surface_flux_into_surface(ts, forcing, ICE_ALBEDO, True) + ICE_CONDUCTIVITY * (
            FREEZING_TEMPERATURE - ts
        ) / thickness

    if balance(MELTING_TEMPERATURE) >= 0.0:
        surface_temperature = MELTING_TEMPERATURE
        surface_melt = balance(MELTING_TEMPERATURE) / VOLUMETRIC_LATENT_HEAT  # m/s, >= 0
    else:
        low, high = 150.0, MELTING_TEMPERATURE
        for _ in range(200):
            mid = 0.5 * (low + high)
            if balance(mid) > 0.0:
                low = mid
            else:
                high = mid
        surface_temperature = 0.5 * (low + high)
        surface_melt = 0.0
    conductive_up = ICE_CONDUCTIVITY * (FREEZING_TEMPERATURE - surface_temperature) / thickness
    bottom_growth = (conductive_up - OCEAN_HEAT_FLUX) / VOLUMETRIC_LATENT_HEAT
    return bottom_growth - surface_melt


# ---------------------------------------------------------------------------------------------
def interpolate_table(table_m_per_s, thickness, day_of_year):
    """Same interpolation as seaice::GrowthTable (linear in h, periodic linear between mid-months)."""
    levels = np.asarray(THICKNESS_LEVELS)
    mids = np.array([mid_month_day_of_year(m) for m in range(12)])
    t = day_of_year % 365.0
    if t < mids[0]:
        lower, upper, weight = 11, 0, (t + 365.0 - mids[11]) / (mids[0] + 365.0 - mids[11])
    elif t >= mids[11]:
        lower, upper, weight = 11, 0, (t - mids[11]) / (mids[0] + 365.0 - mids[11])
    else:
        lower = int(np.searchsorted(mids, t, side="right") - 1)
        upper = lower + 1
        weight = (t - mids[lower]) / (mids[upper] - mids[lower])
    h = min(max(thickness, 0.0), levels[-1])
    row_low = np.interp(h, levels, table_m_per_s[lower])
    row_high = np.interp(h, levels, table_m_per_s[upper])
    return (1.0 - weight) * row_low + weight * row_high


def equilibrium_cycle(table_m_per_s, start_thickness, years=60, steps_per_day=4):
    """Integrate dh/dt = f(h, t) (one column of fully ice-covered ice) to its periodic cycle."""
    h = start_thickness
    dt_days = 1.0 / steps_per_day
    history = []
    for year in range(years):
        history = []
        for step in range(365 * steps_per_day):
            day = step * dt_days
            h = max(0.0, h + interpolate_table(table_m_per_s, h, day) * dt_days * SECONDS_PER_DAY)
            history.append(h)
    return min(history), max(history), float(np.mean(history))


def main():
    global CLOUD_FRACTION, ICE_ALBEDO, OCEAN_HEAT_FLUX
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--iabp", default="../shared/data/iabp-2024")
    parser.add_argument("--out", default="data/growth-table/default_growth_table.csv")
    # Sensitivity studies only; the shipped table uses the defaults above.
    parser.add_argument("--cloud-fraction", type=float, default=CLOUD_FRACTION)
    parser.add_argument("--ice-albedo", type=float, default=ICE_ALBEDO)
    parser.add_argument("--ocean-heat-flux", type=float, default=OCEAN_HEAT_FLUX)
    args = parser.parse_args()
    CLOUD_FRACTION, ICE_ALBEDO, OCEAN_HEAT_FLUX = (
        args.cloud_fraction,
        args.ice_albedo,
        args.ocean_heat_flux,
    )

    per_month = read_iabp_monthly(args.iabp)
    covered = [m for m in range(12) if len(per_month[m]["iTa"]) >= 10]
    ita = {m: float(np.mean(per_month[m]["iTa"])) for m in covered}
    coef = fit_annual_harmonic(covered, [ita[m] for m in covered])
    wind_covered = [w for m in covered for w in per_month[m]["wind"]]
    wind_all_months = float(np.mean(wind_covered))

    forcing_rows = []
    table = []
    for m in range(12):
        if m in covered:
            air_celsius, source = ita[m], f"IABP 2024 iTa_2m, {len(per_month[m]['iTa'])} buoys"
            wind = float(np.mean(per_month[m]["wind"]))
        else:
            air_celsius, source = harmonic(coef, m), "annual harmonic fitted to the covered months"
            wind = wind_all_months
        air_temperature = air_celsius + 273.15
        day = mid_month_day_of_year(m)
        shortwave = incoming_shortwave(day, air_temperature)
        longwave = incoming_longwave(air_temperature)
        forcing = (air_temperature, wind, shortwave, longwave)
        measured = per_month[m]["Ta"]
        measured_text = f"{np.mean(measured):.2f} ({len(measured)} buoys)" if measured else "n/a"
        forcing_rows.append((m, air_celsius, wind, shortwave, longwave, source, measured_text))
        table.append([growth_rate(h, forcing) for h in THICKNESS_LEVELS])
    table = np.array(table)  # m/s
    table_cm_per_day = table * 100.0 * SECONDS_PER_DAY

    header = [
        "# Ice growth-rate table for seaice::GrowthTable (month x mean ice thickness).",
        "# THIS IS NOT THE THORNDIKE ET AL. (1975) TABLE. It is computed by a zero-layer thermodynamic",
        "# sea-ice model (Semtner 1976) with a Parkinson & Washington (1979) surface energy balance,",
        "# snow-free, bare-ice albedo %.2f, open-water albedo %.2f, cloud fraction %.2f, ocean heat flux %.1f W/m^2,"
        % (ICE_ALBEDO, OCEAN_ALBEDO, CLOUD_FRACTION, OCEAN_HEAT_FLUX),
        "# latitude %.0f N, forced by monthly mean 2 m air temperature and wind from the IABP 2024 buoys"
        % LATITUDE_DEG,
        "# (Jan-Aug; Sep-Dec temperature from a fitted annual harmonic). Method: docs/thermodynamics.md.",
        "# Reproduce: /usr/bin/python3 experiments/scripts/make_growth_table.py --iabp ../shared/data/iabp-2024 --out data/growth-table/default_growth_table.csv",
        "# Format: '#' lines are comments; header row 'month' then thickness levels in m (strictly",
        "# increasing, first 0 = open water); 12 rows, month 1..12 (value at mid-month), rates in cm/day,",
        "# positive = growth, negative = melt.",
        "# units: thickness m, rate cm/day",
        "# Forcing per month: month, air temperature C, wind m/s, incoming shortwave W/m^2, incoming longwave W/m^2, source",
    ]
    for m, air_celsius, wind, sw, lw, source, _ in forcing_rows:
        header.append(f"#   {m + 1:2d}, {air_celsius:7.2f}, {wind:5.2f}, {sw:6.1f}, {lw:6.1f}, {source}")
    lines = header + ["month," + ",".join(f"{h:g}" for h in THICKNESS_LEVELS)]
    for m in range(12):
        lines.append(f"{m + 1}," + ",".join(f"{v:.4f}" for v in table_cm_per_day[m]))
    plotting.write_text(args.out, "\n".join(lines) + "\n")

    print("Forcing: month, iTa_2m C (used), measured Ta C (QC'd, cross-check), wind m/s, SW, LW W/m^2")
    for m, air_celsius, wind, sw, lw, source, measured_text in forcing_rows:
        print(f"  {MONTH_NAMES[m]} {air_celsius:7.2f}  {measured_text:>18}  {wind:5.2f} {sw:6.1f} {lw:6.1f}  {source}")
    print("Harmonic fit (C): a0=%.3f a1=%.3f b1=%.3f" % tuple(coef))
    print("Table (cm/day):")
    print("  h(m):  " + " ".join(f"{h:7g}" for h in THICKNESS_LEVELS))
    for m in range(12):
        print(f"  {MONTH_NAMES[m]}:   " + " ".join(f"{v:7.3f}" for v in table_cm_per_day[m]))
    for start in (0.0, 3.0):
        low, high, mean = equilibrium_cycle(table, start)
        print(f"Equilibrium cycle from h={start} m: min {low:.3f} m, max {high:.3f} m, mean {mean:.3f} m")


if __name__ == "__main__":
    main()
