"""Dataset converters: a dataset's native layout -> a validated format-v1 folder (``convert`` command).

One module per dataset (:mod:`.pairs`, :mod:`.vl_cmu_cd`, :mod:`.pcd`, :mod:`.changesim`,
:mod:`.nclt`), each a :class:`~.converter.Converter` configured by ``conf/converter/<name>.yaml``; they
share :class:`~.builder.BenchmarkBuilder` (copying, masks to annotations, validation).
"""

from lcdicd_zoo.data.convert.base import ConvertError
from lcdicd_zoo.data.convert.builder import BenchmarkBuilder
from lcdicd_zoo.data.convert.converter import Converter

__all__ = ["BenchmarkBuilder", "ConvertError", "Converter"]
