"""The training stages: one per built-in training method (sft, dpo, cpo), registered here in their order.

Imported only by the stage registry (``STAGE_MODULES``), so the training stages
take their place in the chain after base_model. The stage class is
:class:`pipeline.train.stage.TrainingStage`; the methods are in
:mod:`pipeline.train.methods` (docs/adding-a-training-method.md).
"""

from pipeline.train.methods import BUILTIN
from pipeline.train.stage import register_method

for method in BUILTIN:
    register_method(method)
