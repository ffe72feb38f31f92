"""``granheat materials [NAME|FILE ...]``: the materials granheat finds, and their values."""

import typer


def materials(
    names: list[str] = typer.Argument(None, help="Materials by name, or material .toml files "
                                                 "(none: list what granheat finds)."),
    temperature: str = typer.Option("300degC", "--temperature", "-T",
                                    help="Temperature of the temperature-dependent values."),
):
    """List the materials granheat finds, or print the properties of the ones named.

    Without names: the built-in materials and those in the folders of GRANHEAT_MATERIALS.
    With names: every property in SI, at --temperature where it depends on it; for
    particles, also whether the file gives every property that a study of them reads
    (docs/materials.md, docs/reproduce.md "Your own particles")."""
    from granheat.materials import available, material, user_material_dirs
    from granheat.study.config import PARTICLE_PROPERTIES
    from granheat.units import to_si

    if not names:
        typer.echo("built-in: " + ", ".join(available()))
        for folder in user_material_dirs():
            found = sorted(p.stem for p in folder.glob("*.toml")) if folder.is_dir() else []
            typer.echo(f"{folder}: " + (", ".join(found) or "(no material files)"))
        return
    t = to_si(temperature, "K", "--temperature")
    for name in names:
        mat = material(name)
        typer.echo(f"{mat.name} ({mat.kind}): {mat.description}")
        for prop, table in sorted(mat.properties.items()):
            at = f" at {t - 273.15:g} degC" if table.temperatures else ""
            value = table.at(t if table.temperatures else None, extrapolate=True)
            out = (" (outside its table: extrapolated)" if table.temperatures
                   and not table.temperatures[0] <= t <= table.temperatures[-1] else "")
            typer.echo(f"  {prop} = {value:.6g} {table.unit}{at}{out}")
        if mat.kind == "particles":
            missing = [p for p in PARTICLE_PROPERTIES if not mat.has(p)]
            typer.echo("  study: " + (f"missing {', '.join(missing)}" if missing
                                      else "gives every property a study reads"))
