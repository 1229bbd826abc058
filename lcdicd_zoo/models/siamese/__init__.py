"""The siamese change detectors: networks trained on train pairs with change masks (architecture §6.14)."""
