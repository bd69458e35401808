"""Hydra plugin: registers spirob_olr's config schema (``schema/<group>``) before any composition.

Hydra imports every module under ``hydra_plugins`` when it starts (the CLI, DVC's ``dvc exp run``
composition, the tests), so each conf/ group file can compose onto its typed schema.
"""

from hydra.core.config_search_path import ConfigSearchPath
from hydra.plugins.search_path_plugin import SearchPathPlugin

from spirob_olr.schema import register_schemas


class SpirobSchemaPlugin(SearchPathPlugin):
    """Adds no search path; stores the schema in the ConfigStore when Hydra builds its search path."""

    def manipulate_search_path(self, search_path: ConfigSearchPath) -> None:
        register_schemas()
