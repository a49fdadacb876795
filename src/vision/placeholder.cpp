namespace clearbag::vision {}
