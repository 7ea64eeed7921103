# repetita-model CLI
