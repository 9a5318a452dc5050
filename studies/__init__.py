"""Study scripts on top of the public exuloco API: wear, modal validation, controller design."""
